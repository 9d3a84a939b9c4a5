"""One loader for every profile: ``wrprofile.load(spec)`` takes a standard name, a file or a Profile.

``load("60E1")`` gives the shipped standard profile, ``load("worn.whl")`` reads a file
(format, kind, units and directions detected; ``docs/formats.md``), and a
:class:`~wrprofile.profile.Profile` passes through.  An existing file wins over a
standard name.  :func:`as_profile` is the same for the APIs that take a profile
(``Setup.from_profiles("S1002", "60E1")``); the older entry points stay as thin aliases
(``wrprofile.io.read_profile`` for files, ``wrprofile.io.load_profile``,
``wrprofile.standards.standard_profile`` for names).

This module is at the edge (it reads files through :mod:`wrprofile.io`); the numeric
core imports it only where it is given something that is not yet a ``Profile``.
"""

from __future__ import annotations

import os

from wrprofile.errors import ProfileError, ProfileKindError
from wrprofile.profile import Profile

__all__ = ["load", "as_profile"]


def load(spec, *, kind: str | None = None, side: str | None = None, **options) -> Profile:
    """A profile from a standard name, a file path or a Profile.

    Parameters
    ----------
    spec : str, path-like or Profile
        ``"S1002"``, ``"60E1"``, ``"UIC60"`` … (``wrprofile.standards.STANDARD_NAMES``), a
        profile file (MiniProf, SIMPACK, KPF, VAMPIRE, CSV), or a Profile.
    kind : {"wheel", "rail"}, optional
        The kind expected (``ProfileKindError`` naming why it is the other one).
    side : {"right", "left"}, optional
        Where the profile is used; default the file's own declaration, else right (a
        Profile given keeps its side unless ``side`` is given).
    **options
        Reading options of :func:`wrprofile.io.read_profile` (files only), e.g.
        ``align=False``, ``smoothing=...``, ``part=2``.

    Returns
    -------
    Profile

    Raises
    ------
    ProfileError
        A name that is no standard profile and no file (the message lists the names).
    ProfileKindError
        A wheel where a rail is expected or the reverse.

    Examples
    --------
    >>> import wrprofile
    >>> wrprofile.load("60E1").kind
    'rail'
    """
    if isinstance(spec, Profile):
        if options:
            raise ProfileError(f"reading options ({', '.join(sorted(options))}) apply to files, not to the Profile "
                               f"{spec.label} given")
        if kind is not None and spec.kind != kind:
            raise ProfileKindError(f"a {spec.kind} given where a {kind} is expected: the Profile {spec.label}")
        return spec if side is None else spec.with_side(side)
    if not isinstance(spec, (str, os.PathLike)):
        raise ProfileError(f"a profile is a standard name, a file path or a Profile, got {type(spec).__name__} "
                           f"{spec!r}")
    if not os.path.lexists(os.fspath(spec)) and set(options) <= {"align"}:
        # nothing of that name on disk: a standard name, loaded without importing the file readers
        # (wrprofile.io, a third of the start-up of ``wrprofile contact``); the same as load_profile
        from wrprofile.standards import load_standard

        return load_standard(os.fspath(spec), kind=kind, side=side, **options)
    from wrprofile.io import load_profile

    return load_profile(os.fspath(spec), kind=kind, side=side, **options)


def as_profile(spec, *, kind: str | None = None) -> Profile:
    """``spec`` as a Profile (:func:`load`), for the APIs that take a profile."""
    return load(spec, kind=kind)
