"""Reading profile files: format detection, conversion to the canonical frame, alignment.

:func:`read_profile` is the one entry point.  The format is chosen by the file's content
and extension together (``docs/formats.md``):

=============  =======================================  ======================================
format         content signature                        extensions
=============  =======================================  ======================================
``miniprof``   ``MINIPROF``/``#MINIWHEELPROF`` in the   ``.whl`` ``.ban`` ``.mpt``
               first lines, ``[FileInfo]``, or MiniProf
               ``Key=Value`` keys (``ColumnDef``...)
``simpack``    ``header.begin``/``spline.begin`` and    ``.prw`` ``.prr``
               ``point.begin``
``vampire``    first line ``WHEELPROFILE``/``RAILPROFILE``  ``.whe`` ``.rai``
``kpf``        (plain columns)                          ``.wheel`` ``.rail``
``csv``        ``#`` header and/or columns of numbers   ``.csv`` ``.txt`` ``.dat``, anything else
=============  =======================================  ======================================

A recognisable content signature wins over the extension (and the step says so);
``fmt=`` forces a format.  Then, for every profile (:func:`build_profile`):

1. finite values, at least 10 points, no gross outlier (``ProfileError``); more than
   :data:`MAX_POINTS` points are averaged down (:func:`decimate`, with a warning);
2. units (:func:`wrprofile.convention.resolve_units`, ``UnitError``);
3. kind and axis directions (:func:`wrprofile.convention.orient`:
   ``ProfileKindError``/``ConventionError``);
4. the lateral reference of the format (MiniProf wheels: ``X = 0`` is the flange back);
5. canonical point order (reversed when the file runs field → flange back / gauge);
6. the :class:`~wrprofile.profile.Profile` (its own checks: repeated, zig-zag, loops);
7. alignment (:func:`wrprofile.convention.align_profile`) unless ``align=False``.

Each step is recorded in ``Provenance.steps``.
"""

from __future__ import annotations

import errno
import os
import stat
import warnings
from pathlib import Path
from typing import Literal

import numpy as np

from wrprofile.convention import (
    Hint,
    Orientation,
    align_profile,
    check_direction,
    check_kind,
    check_raw_points,
    check_units,
    drop_repeated,
    kind_mismatch_message,
    orient,
    repair_stitches,
    resolve_units,
)
from wrprofile.errors import ProfileError, ProfileFormatError, ProfileKindError, WrProfileWarning
from wrprofile.io._raw import RawProfile, check_facts, read_text_and_encoding
from wrprofile.io.csvfmt import parse_csv_text
from wrprofile.io.kpf import parse_kpf_text
from wrprofile.io.miniprof import looks_like_miniprof, parse_miniprof_text
from wrprofile.io.simpack import looks_like_simpack, parse_simpack_text
from wrprofile.io.vampire import looks_like_vampire, parse_vampire_text
from wrprofile.profile import SIDES, Profile, Provenance

__all__ = ["read_profile", "read_profiles", "load_profile", "read_raw", "build_profile", "detect_format",
           "READ_FORMATS", "EXTENSIONS"]

Format = Literal["csv", "miniprof", "simpack", "kpf", "vampire"]
#: Formats the readers understand.
READ_FORMATS: tuple[str, ...] = ("csv", "miniprof", "simpack", "kpf", "vampire")
#: File extension -> format.
EXTENSIONS: dict[str, str] = {
    ".csv": "csv", ".txt": "csv", ".dat": "csv",
    ".whl": "miniprof", ".ban": "miniprof", ".mpt": "miniprof",
    ".prw": "simpack", ".prr": "simpack",
    ".wheel": "kpf", ".rail": "kpf",
    ".whe": "vampire", ".rai": "vampire",
}


def _check_format(fmt: str | None) -> str | None:
    if fmt is None:
        return None
    f = str(fmt).strip().lower()
    if f not in READ_FORMATS:
        raise ProfileFormatError(f"unknown profile format {fmt!r}; known: {', '.join(READ_FORMATS)}")
    return f


def detect_format(path: Path, text: str) -> tuple[str, str]:
    """The format of a profile file and a sentence saying how it was chosen."""
    ext = path.suffix.lower()
    by_ext = EXTENSIONS.get(ext)
    if looks_like_vampire(text):
        by_content, what = "vampire", "a VAMPIRE first line"
    elif looks_like_simpack(text):
        by_content, what = "simpack", "SIMPACK sections"
    elif (mp := looks_like_miniprof(text)) is not None:
        by_content, what = "miniprof", f"a MiniProf {mp} header"
    else:
        by_content, what = None, None
    if by_content is None:
        fmt = by_ext if by_ext in ("kpf", "csv") else "csv"
        if by_ext not in (None, "kpf", "csv"):
            raise ProfileFormatError(
                f"{path}: the extension {ext} means {by_ext}, but the content has no {by_ext} structure "
                "(plain columns?); pass fmt='csv' (CLI --format csv) to read it as plain columns"
            )
        how = f"format {fmt}: {'extension ' + ext if by_ext else 'plain columns (no format signature)'}"
        return fmt, how
    if by_ext is not None and by_ext != by_content:
        return by_content, f"format {by_content}: the content has {what} (the extension {ext} suggests {by_ext})"
    return by_content, f"format {by_content}: {what}" + (f" and the extension {ext}" if by_ext else "")


def _parse(fmt: str, text: str, path: Path) -> list[RawProfile]:
    if fmt == "csv":
        return [parse_csv_text(text, path)]
    if fmt == "miniprof":
        return parse_miniprof_text(text, path)
    if fmt == "simpack":
        return [parse_simpack_text(text, path)]
    if fmt == "kpf":
        return [parse_kpf_text(text, path)]
    return parse_vampire_text(text, path)


def read_raw(path, *, fmt: str | None = None) -> list[RawProfile]:
    """Parse a file into raw profiles (no conversion yet); one per part or side."""
    path = Path(path)
    fmt = _check_format(fmt)
    text, encoding = read_text_and_encoding(path)
    if fmt is None:
        fmt, how = detect_format(path, text)
    else:
        how = f"format {fmt} (given)"
    raws = _parse(fmt, text, path)
    for r in raws:
        r.steps.insert(0, how)
        if encoding:
            r.steps.insert(1, encoding)
    return raws


#: Most points a profile keeps from a file; above, consecutive points are averaged (``docs/formats.md`` §2.1).
MAX_POINTS = 5000


def decimate(u: np.ndarray, v: np.ndarray, label: str) -> tuple[np.ndarray, np.ndarray, str | None]:
    """Average consecutive blocks of points when there are more than :data:`MAX_POINTS`.

    The largest real gauge files seen stay untouched (``SNX00500.mpt``: 4285 and 4598 points,
    median spacing 0.007 and 0.02 mm; MiniProf wheels: 650-730 points, 0.25-0.3 mm); a file
    with millions of points (a resampled or synthetic profile) is reduced to between
    ``MAX_POINTS / 2`` and ``MAX_POINTS`` points by the mean of
    ``k = ceil(n / MAX_POINTS)`` consecutive points each, which also averages their noise.
    A documented choice (not from a standard); the step and a
    :class:`~wrprofile.errors.WrProfileWarning` say so.

    Returns
    -------
    u, v : numpy.ndarray
    step : str or None
        None when nothing was done.
    """
    n = u.size
    if n <= MAX_POINTS:
        return u, v, None
    k = -(-n // MAX_POINTS)
    starts = np.arange(0, n, k)
    sizes = np.diff(np.append(starts, n))
    ud = np.add.reduceat(u, starts) / sizes
    vd = np.add.reduceat(v, starts) / sizes
    spacing = float(np.median(np.hypot(np.diff(u[: min(n, 100001)]), np.diff(v[: min(n, 100001)]))))
    step = (f"decimated: {n} points are more than the {MAX_POINTS} a profile keeps (real gauge files have a "
            f"few thousand; median spacing {spacing:.2g} mm); each {k} consecutive points averaged into one, "
            f"{ud.size} points kept")
    warnings.warn(f"{label}: {step}", WrProfileWarning, stacklevel=3)
    return ud, vd, step


def build_profile(
    raw: RawProfile,
    *,
    kind: str | None = None,
    side: str | None = None,
    units: str | None = None,
    y_direction: str | None = None,
    z_direction: str | None = None,
    align: bool = True,
    smoothing: float | None = None,
    drop_duplicates: bool = False,
    repair: bool = True,
) -> tuple[Profile, Orientation]:
    """Convert a :class:`RawProfile` to a canonical :class:`Profile` (module docstring, steps 1-7)."""
    label = raw.file
    kind, units = check_kind(kind), check_units(units)
    y_direction, z_direction = check_direction(y_direction, "y"), check_direction(z_direction, "z")
    if side is not None and side not in SIDES:
        raise ProfileError(f"side must be one of {', '.join(SIDES)}, got {side!r}")
    u0, v0 = np.asarray(raw.u, float), np.asarray(raw.v, float)
    check_raw_points(u0, v0, label)
    steps = list(raw.steps)
    u0, v0, dstep = decimate(u0, v0, label)
    if dstep:
        steps.append(dstep)
    if drop_duplicates:
        u0, v0, step = drop_repeated(u0, v0, raw.axes)
        if step:
            steps.append(step)
    if repair:
        n_raw = u0.size
        u0, v0, rsteps = repair_stitches(u0, v0, axes=raw.axes, label=label)
        steps += rsteps
        if u0.size != n_raw:  # points were removed: check what is left (the same points passed above)
            check_raw_points(u0, v0, label)
    factor, ustep = resolve_units(u0, v0, option=units, declared=raw.units, label=label)
    steps.append(ustep)
    u, v = u0 * factor, v0 * factor
    ua, va = raw.axes
    khints = list(raw.kind)
    if kind is not None:
        khints.insert(0, Hint(kind, "option", f"the kind option ({kind})"))
    yopt = [Hint(y_direction, "option", f"the y-direction option ({y_direction})")] if y_direction else []
    zopt = [Hint(z_direction, "option", f"the z-direction option ({z_direction})")] if z_direction else []

    # the format conventions depend on the kind: orient() picks them once the kind is known
    yh = {k: yopt + ([raw.file_y] if raw.file_y else []) + ([raw.format_y[k]] if k in raw.format_y else [])
          for k in ("wheel", "rail")}
    zh = {k: zopt + ([raw.file_z] if raw.file_z else []) + ([raw.format_z[k]] if k in raw.format_z else [])
          for k in ("wheel", "rail")}
    o = orient(u, v, kind=khints, y=yh, z=zh, axes=raw.axes, label=label)
    steps += list(o.steps)
    u_ref, y_ref, reftext = raw.lateral_ref.get(o.kind, (0.0, 0.0, ""))
    y = o.y_sign * (u - u_ref * factor) + y_ref
    z = o.z_sign * v
    if reftext:
        sign = "+" if o.y_sign > 0 else "-"
        steps.append(f"lateral reference: {reftext}: y = {sign}({ua} - {u_ref * factor:g}) {y_ref:+g}")
    if y[-1] < y[0]:
        y, z = y[::-1], z[::-1]
        end = "the flange back" if o.kind == "wheel" else "the gauge side"
        steps.append(f"point order reversed: the file runs from the field side to {end}; canonical order is "
                     f"{end} -> field side")
    if side is None:
        if raw.side is not None:
            side = raw.side.value
            steps.append(f"side: {side} ({raw.side.reason})")
        else:
            side = "right"
            steps.append("side: right (the default: the file declares no side; pass side= (CLI --side) if it is "
                         "a left profile)")
    elif raw.side is not None and raw.side.value != side:
        steps.append(f"side: {side} (given; {raw.side.reason} says {raw.side.value})")
    if smoothing is None and raw.smoothing is not None:
        smoothing = raw.smoothing
        what = "generalised cross-validation" if smoothing == "gcv" else f"lam = {smoothing:g}"
        steps.append(f"smoothing: {what} ({raw.smoothing_reason or 'from the file'}; pass smoothing= to override)")
    kept, fsteps = check_facts(raw.facts, "header facts")
    steps += fsteps
    facts = tuple(kept.items())
    if facts:
        steps.append("header facts kept in the provenance: " + ", ".join(f"{k} = {v}" for k, v in facts))
    prov = Provenance(source=raw.source or raw.layout, file=raw.file, format=raw.format, steps=tuple(steps),
                      facts=facts)
    analytic = raw.analytic
    if analytic:
        noise = _declared_analytic_noise(y, z)
        if noise > ANALYTIC_MAX_NOISE:
            analytic = False
            prov = prov.with_step(
                f"the header declares the points analytic (sampled from an exact definition), but they scatter by "
                f"{noise:.4f} mm about a smooth curve (more than {ANALYTIC_MAX_NOISE:g} mm): read as measured data "
                "and smoothed at the noise level")
    profile = Profile(raw.name, y, z, kind=o.kind, side=side, provenance=prov, smoothing=smoothing,
                      analytic=analytic)
    if align:
        profile = align_profile(profile)
    else:
        profile = profile.with_points(profile.y, profile.z, "not aligned (align=False): the file's origin is kept")
    return _with_smoothing_step(profile), o


def _with_smoothing_step(profile: Profile) -> Profile:
    """``profile`` with a last step saying how its curve was made: strength, residual, estimated noise.

    The fit is shared with the new object (same points), so this costs no refit.
    """
    return profile._copy(provenance=profile.provenance.with_step(f"curve: {profile.smoothing_description}"))


def _pick_part(raws: list[RawProfile], *, side: str | None, part: int | None, path: Path) -> tuple[RawProfile, str | None]:
    if len(raws) == 1:
        if part not in (None, 1):
            raise ProfileFormatError(f"{path}: has one profile; part={part} does not exist")
        return raws[0], None
    if raws[0].format == "vampire":
        if part is not None:
            raise ProfileFormatError(f"{path}: a VAMPIRE file has a left and a right side; choose with side=, not part=")
        s = side or "right"
        raw = next(r for r in raws if r.side is not None and r.side.value == s)
        return raw, f"VAMPIRE file with both sides: the {s} side read ({'default' if side is None else 'side=' + s})"
    n = 1 if part is None else int(part)
    if not 1 <= n <= len(raws):
        raise ProfileFormatError(f"{path}: part {part} does not exist; the file has parts 1..{len(raws)}")
    note = (f"multi-part file with {len(raws)} parts: part {n} read"
            + (" (the default, the first part; read_profiles reads all)" if part is None else ""))
    return raws[n - 1], note


def _read(path, *, kind=None, fmt=None, side=None, units=None, y_direction=None, z_direction=None, align=True,
          smoothing=None, part=None, drop_duplicates=False, repair=True) -> tuple[Profile, Orientation]:
    path = Path(path)
    raws = read_raw(path, fmt=fmt)
    raw, note = _pick_part(raws, side=side, part=part, path=path)
    if note:
        raw.steps.insert(1, note)
    vampire_side = raws[0].format == "vampire"
    return build_profile(raw, kind=kind, side=None if vampire_side else side, units=units, y_direction=y_direction,
                         z_direction=z_direction, align=align, smoothing=smoothing, drop_duplicates=drop_duplicates,
                         repair=repair)


def read_profile(
    path,
    *,
    kind: str | None = None,
    fmt: str | None = None,
    side: str | None = None,
    units: str | None = None,
    y_direction: str | None = None,
    z_direction: str | None = None,
    align: bool = True,
    smoothing: float | None = None,
    part: int | None = None,
    drop_duplicates: bool = False,
    repair: bool = True,
) -> Profile:
    """Read a wheel or rail profile file into a canonical, aligned :class:`Profile`.

    Parameters
    ----------
    path : str or Path
        The file.
    kind : {"wheel", "rail"} or None
        None detects it (file declaration, shape, extension).  Given, it overrides the
        extension where the shape cannot tell; it must not contradict the file's own
        declaration, a flange in the data, or a rail head without a flange unless the
        file declares a wheel or has a wheel extension (``ProfileKindError``).
    fmt : {"csv", "miniprof", "simpack", "kpf", "vampire"} or None
        None chooses by content and extension.
    side : {"right", "left"} or None
        Where the profile is used; None takes the file's declaration (MiniProf ``Side=``,
        CSV header), else ``"right"``.  For a VAMPIRE file it selects the side to read.
    units : {"mm", "m"} or None
        Units of the file's numbers; None uses the file's declaration, else millimetres
        when the points span 5-500 (``UnitError`` when they would fit only as metres).
    y_direction : {"field", "track"} or None
        Direction of the file's lateral axis; None detects it.
    z_direction : {"down", "up"} or None
        Direction of the file's vertical axis; None detects it.
    align : bool
        Align to the canonical origin (wheel: flange back at -70 when measured, z(0) = 0;
        rail: top at z = 0, head centre / gauge point; see :mod:`wrprofile.convention`).
    smoothing : float or None
        Smoothing-spline parameter ``lam``; None chooses the strength automatically for
        measured data (discrepancy principle, :class:`wrprofile.profile.Profile`), ``"gcv"``
        by generalised cross-validation, ``0`` interpolates.
    part : int or None
        Part of a multi-part ``.mpt`` file (1-based); None reads the first.
    drop_duplicates : bool
        Drop points repeating the previous one (closer than 1e-6 mm) instead of failing.
    repair : bool
        Remove up to three isolated stitch points where the point list turns back on
        itself (:func:`wrprofile.convention.repair_stitches`, reported); False fails on
        them instead (``ProfileError``).

    Returns
    -------
    Profile
        With every conversion and decision in ``provenance.steps``.

    Raises
    ------
    ProfileFormatError, ProfileError, UnitError, ConventionError, ProfileKindError
    """
    if not Path(str(path)).exists() and _is_standard_name(path):  # read_profile("60E1"): alias of wrprofile.load
        return load_profile(str(path), kind=kind, side=side or "right", fmt=fmt, units=units, y_direction=y_direction,
                            z_direction=z_direction, align=align, smoothing=smoothing, part=part,
                            drop_duplicates=drop_duplicates, repair=repair)
    return _read(path, kind=kind, fmt=fmt, side=side, units=units, y_direction=y_direction, z_direction=z_direction,
                 align=align, smoothing=smoothing, part=part, drop_duplicates=drop_duplicates, repair=repair)[0]


def _is_standard_name(spec) -> bool:
    from wrprofile import standards

    try:
        standards.canonical_name(str(spec))
    except ProfileError:
        return False
    return True


def read_profiles(
    path,
    *,
    kind: str | None = None,
    fmt: str | None = None,
    units: str | None = None,
    y_direction: str | None = None,
    z_direction: str | None = None,
    align: bool = True,
    smoothing: float | None = None,
    drop_duplicates: bool = False,
    repair: bool = True,
) -> list[Profile]:
    """Every profile of a file: the parts of a ``.mpt`` file, both sides of a VAMPIRE file
    (``[left, right]``), or the one profile of any other file.  Options as :func:`read_profile`."""
    raws = read_raw(path, fmt=fmt)
    out = []
    for i, raw in enumerate(raws, start=1):
        if len(raws) > 1 and raw.format != "vampire":
            raw.steps.insert(1, f"multi-part file with {len(raws)} parts: part {i}")
        out.append(build_profile(raw, kind=kind, units=units, y_direction=y_direction, z_direction=z_direction,
                                 align=align, smoothing=smoothing, drop_duplicates=drop_duplicates,
                                 repair=repair)[0])
    return out


def _is_input_file(path: Path) -> bool:
    """True when ``path`` is something to read as a profile file, False when nothing is there.

    Regular files, named pipes and ``/dev/fd/N`` (a shell's ``<(...)``) are read (the size
    limit of the readers guards against endless devices).  What exists but cannot be a
    profile file is an ``OSError`` naming it: a directory, a symlink loop, a dangling link.
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if path.is_symlink():
            raise FileNotFoundError(errno.ENOENT, f"No such file or directory (a dangling symbolic link to "
                                                  f"{os.readlink(path)})", str(path)) from None
        return False
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OSError(errno.ELOOP, "Too many levels of symbolic links (a symlink loop)", str(path)) from None
        if exc.errno in (errno.ENAMETOOLONG, errno.ENOTDIR, errno.EINVAL):
            return False  # not a usable path: perhaps a standard name
        raise
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "Is a directory, not a profile file (give a file in it)", str(path))
    return True


def load_profile(spec: str, *, kind: str | None = None, side: str | None = "right", **options) -> Profile:
    """A standard profile by name, or a profile file.

    Parameters
    ----------
    spec : str
        A standard name (``wrprofile.standards.STANDARD_NAMES``, aliases such as ``UIC60``)
        or a file path.  An existing file wins over a name.
    kind : {"wheel", "rail"} or None
        The kind expected.  A profile of the other kind raises ``ProfileKindError``
        naming why it is the other kind, also when only a weak shape guess (a rail head
        and no flange) made it a rail: only the file itself (a declaration or its
        extension) can make such points a wheel.  A file whose kind cannot be detected
        at all is read as the kind expected (recorded as the kind option).
    side : {"right", "left"} or None
        Where the profile is used; None takes a file's own declaration (MiniProf
        ``Side=``, CSV header), else right.
    **options
        :func:`read_profile` options, for files only: a standard profile refuses any
        other than ``align=False`` (``ProfileError`` naming them), which keeps its own
        origin - the canonical one, so nothing moves (recorded).

    Raises
    ------
    ProfileKindError, ProfileError and the errors of :func:`read_profile`
    """
    kind = check_kind(kind)
    path = Path(str(spec))
    if _is_input_file(path):
        try:
            profile, o = _read(path, kind=None, side=side, **options)
        except ProfileKindError:
            if kind is None:
                raise
            # the kind could not be detected: read it as the kind expected (recorded as an option)
            return _read(path, kind=kind, side=side, **options)[0]
        if kind is not None and profile.kind != kind:
            # whatever decided the kind (even a weak shape guess): the expectation of the caller is not
            # evidence about the file (docs/formats.md §5.1)
            raise ProfileKindError(kind_mismatch_message(profile.kind, kind, str(spec), o.kind_reason, o.kind_source))
        return profile
    from wrprofile import standards

    name = standards.standard_name_of(str(spec))
    unknown = sorted(set(options) - set(_READ_DEFAULTS))
    if unknown:
        raise TypeError(f"load_profile() got unexpected keyword argument(s): {', '.join(unknown)}")
    bad = [k for k, v in options.items() if k != "align" and v != _READ_DEFAULTS[k]]
    if bad:
        given = ", ".join(f"{k}={options[k]!r} (CLI {_CLI_FLAGS[k]})" for k in sorted(bad))
        raise ProfileError(
            f"reading options apply to files, not to the standard profile {name}: {given}; a standard profile is "
            "generated from its definition in the canonical frame and interpolated exactly - drop the option, or "
            "export it to a file first (wrprofile convert) to read that with options"
        )
    return standards.load_standard(str(spec), kind=kind, side=side, align=options.get("align", True))


#: Defaults of the reading options of :func:`read_profile` (a standard profile accepts only these).
_READ_DEFAULTS = {"fmt": None, "units": None, "y_direction": None, "z_direction": None, "align": True,
                  "smoothing": None, "part": None, "drop_duplicates": False, "repair": True}
_CLI_FLAGS = {"fmt": "--format/--input-format", "units": "--units", "y_direction": "--y-direction",
              "z_direction": "--z-direction", "align": "--no-align", "smoothing": "--smoothing", "part": "--part",
              "drop_duplicates": "--drop-duplicates", "repair": "--no-repair"}


#: Largest scatter [mm] of points that a header may declare analytic: an export of a standard
#: profile scatters by 1e-9 mm or less about its curve (wrprofile.profile.normal_noise_level);
#: a measured or noised copy that kept the header scatters by micrometres or more.
ANALYTIC_MAX_NOISE = 1e-4


def _declared_analytic_noise(y: np.ndarray, z: np.ndarray) -> float:
    """Scatter of points declared analytic about a smooth curve [mm] (normal_noise_level)."""
    from wrprofile.profile import normal_noise_level

    s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))))
    return float(normal_noise_level(s, y, z))
