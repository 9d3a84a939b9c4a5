#!/usr/bin/env python3
"""Write the shipped standard profiles ``profiles/<name>.csv`` and their sidecars ``<name>.csv.json``.

Each file is the exact definition of :mod:`wrprofile.standards` sampled by
:func:`wrprofile.standards.standard_profile_exact` (joint and tangency points exactly,
arc-length spacing <= 0.05 mm), in the canonical CSV layout of ``docs/standards.md``:
the column line ``y_mm,z_mm``, then one row per point with 12 decimals (a plain CSV:
``pandas.read_csv`` loads it); the metadata (kind, side, source, convention, origin,
units, generator) is in the JSON sidecar beside it.

Usage::

    .venv/bin/python tools/generate_profiles.py            # write all
    .venv/bin/python tools/generate_profiles.py --check    # exit 1 if a file differs

The test ``tests/test_standards.py::test_shipped_csv_equals_exact_definition`` proves
that the shipped files equal the definition.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wrprofile.standards import STANDARD_NAMES, csv_filename, generated_csv, generated_sidecar, sidecar_filename

OUT = Path(__file__).resolve().parents[1] / "profiles"  # top level; shipped as the package wrprofile.profiles


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare the files with the definition")
    parser.add_argument("--out", type=Path, default=OUT, help=f"output folder (default {OUT})")
    args = parser.parse_args(argv)
    stale = []
    for name in STANDARD_NAMES:
        for fname, text in ((csv_filename(name), generated_csv(name)), (sidecar_filename(name), generated_sidecar(name))):
            path = args.out / fname
            if args.check:
                if not path.is_file() or path.read_text(encoding="utf-8") != text:
                    stale.append(path.name)
                continue
            args.out.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(text, encoding="utf-8", newline="\n")
            tmp.replace(path)
            print(f"wrote {path}")
    if stale:
        print("out of date: " + ", ".join(stale) + " (run tools/generate_profiles.py)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
