"""Profile files in and out: readers, writers and the conversion to the canonical frame.

Entry points (``docs/formats.md`` describes every format, its detection and convention):

* :func:`read_profile` — one profile from a file (format, kind, units and directions
  detected; every decision in ``Profile.provenance.steps``);
* :func:`read_profiles` — every profile of a multi-part ``.mpt`` or two-sided VAMPIRE file;
* :func:`load_profile` — a standard profile by name or a file, with a kind check;
* :func:`write_profile` — canonical CSV, SIMPACK, GENSYS KPF or MiniProf (atomic).
"""

from wrprofile.io.readers import (
    EXTENSIONS,
    READ_FORMATS,
    build_profile,
    detect_format,
    load_profile,
    read_profile,
    read_profiles,
    read_raw,
)
from wrprofile.io.writers import WRITE_EXTENSIONS, WRITE_FORMATS, format_profile, write_profile

__all__ = [
    "read_profile",
    "read_profiles",
    "load_profile",
    "write_profile",
    "format_profile",
    "read_raw",
    "build_profile",
    "detect_format",
    "READ_FORMATS",
    "WRITE_FORMATS",
    "EXTENSIONS",
    "WRITE_EXTENSIONS",
]
