"""SIMPACK profile files: ``.prw`` (wheel), ``.prr`` (rail) (``docs/formats.md`` §3.3).

Sections ``header.begin … header.end`` (``version``, ``type`` = 0 rail / 1 wheel) and
``spline.begin … spline.end`` with processing options and ``point.begin … point.end``
(rows ``y z [weight]``).  ``!`` starts a comment; a point row starting with ``%`` is
masked (CONTACT's reader skips it because it does not parse).

The spline options are applied in the documented order (eve70a/CONTACT
``matlab/read_simpack.m``), each recorded when it changes anything:

1. ``point.dist.min`` — drop points whose ``|Δy|`` to the last kept point is not larger;
2. ``shift.y``, ``shift.z``;
3. ``rotate`` (angle in ``units.ang.f`` per rad): ``y' = y cos a - z sin a``,
   ``z' = y sin a + z cos a``;
4. ``bound.y.min/max`` — drop points outside (only when min < max);
5. ``bound.z.min/max`` — clip ``z`` (only when min < max);
6. ``mirror.y = 1`` — ``y -> -y``;  7. ``mirror.z = 1`` — ``z -> -z``;
8. ``inversion = 1`` — reverse the point order;
9. ``units.len.f`` — user length units per metre: ``mm = 1000 * value / units.len.f``.

After these, the SIMPACK frame is the canonical one (``z`` down for wheels and rails, ``y``
towards the field side); the shape test checks it.  ``approx.smooth = 0`` asks for an
interpolating spline and is honoured (``smoothing=0``, recorded; ``smoothing=`` overrides
it); a non-zero value is on SIMPACK's own smoothing scale and is not used (the automatic
choice of :class:`wrprofile.profile.Profile` instead).

Writing (:func:`format_simpack`): canonical points, all options neutral,
``units.len.f = 1000``; ``approx.smooth = 0`` for interpolated (analytic) profiles, left
out for smoothed ones so that reading the file back smooths it the same way.  Comment lines
carry what SIMPACK has no key for, and are read back: ``! side: left|right``, for a fixed
``lam`` or ``gcv`` ``! smoothing: VALUE`` (``approx.smooth = 0`` wins), and one
``! fact NAME: VALUE`` per header fact of the profile (identifiers, wheel diameter,
``measured_at``; :attr:`wrprofile.profile.Provenance.facts`).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from wrprofile.convention import Hint
from wrprofile.errors import ProfileFormatError
from wrprofile.io._raw import (RawProfile, fact_from_note, fact_notes, head_lines, numeric_block, one_line,
                               parse_rows, parse_smoothing, smoothing_text)
from wrprofile.profile import Profile

__all__ = ["parse_simpack_text", "format_simpack", "apply_spline_options", "looks_like_simpack"]


def looks_like_simpack(text: str) -> bool:
    """True when the text has SIMPACK ``header``/``spline``/``point`` sections."""
    if "point.begin" not in text or ".begin" not in text.replace("point.begin", "", 1):
        return False
    return bool(_SECTION_BEGIN.search(text)) and bool(_POINT_BEGIN.search(text))


#: A line ``spline.begin`` or ``header.begin`` (blanks and a ``!`` comment allowed around it).
_SECTION_BEGIN = re.compile(r"^[ \t]*(?:spline|header)\.begin[ \t]*(?:!.*)?\r?$", re.MULTILINE)
_POINT_BEGIN = re.compile(r"^[ \t]*point\.begin[ \t]*(?:!.*)?\r?$", re.MULTILINE)


def _value(v: str):
    v = v.strip()
    if len(v) >= 2 and v[0] == v[-1] and v[0] in "'\"":
        return v[1:-1]
    try:
        return float(v)
    except ValueError:
        return v


def _point_block(text: str):
    """The rows between ``point.begin`` and ``point.end`` when they are only numbers (the fast path).

    Returns ``(block, numbered)``: the ``(n, k)`` array (or None) and the ``(line_number, line)``
    pairs still to be read by the line parser (every line when ``block`` is None).
    """
    def not_point_begin(ln):
        return ln.split("!", 1)[0].strip() != "point.begin"

    head, offset, lineno = head_lines(text, not_point_begin)
    eol = text.find("\n", offset)
    end = text.find("point.end", eol + 1) if offset < len(text) and eol >= 0 else -1
    start = text.rfind("\n", 0, end) + 1 if end >= 0 else -1  # the start of the point.end line
    if end >= 0 and not text[start:end].strip():
        block = numeric_block(text[eol + 1 : start])
        if block is not None:
            end_lineno = lineno + 1 + text.count("\n", eol + 1, start)
            rest = text[start:].splitlines()
            numbered = head + [(lineno, text[offset:eol])] + list(enumerate(rest, start=end_lineno))
            return block, numbered
    return None, list(enumerate(text.splitlines(), start=1))


def parse_simpack_text(text: str, path: Path) -> RawProfile:
    """Parse a SIMPACK profile and apply its spline options.

    Raises
    ------
    ProfileFormatError
    """
    header: dict = {}
    spline: dict = {}
    notes: dict = {}  # "! side: left" / "! smoothing: 0.0" comment lines written by wrprofile
    facts: dict = {}  # "! fact stock: Talent" lines: the header facts of the profile's source
    items: list[tuple[int, str]] = []
    masked = 0
    section: list[str] = []
    block, numbered = _point_block(text)
    for lineno, ln in numbered:
        raw = ln.strip()
        if "point" in section and raw.startswith("%"):
            masked += 1
            continue
        if raw.startswith("!"):
            k, sep, v = raw[1:].partition(":")
            if sep and k.strip().lower() in ("side", "smoothing"):
                notes[k.strip().lower()] = (v.strip(), lineno)
            elif sep and (fact := fact_from_note(k, v)) is not None:
                facts.setdefault(*fact)
            continue
        s = raw.split("!", 1)[0].strip()
        if not s:
            continue
        if s.endswith(".begin"):
            section.append(s[: -len(".begin")].strip())
            continue
        if s.endswith(".end"):
            name = s[: -len(".end")].strip()
            if not section or section[-1] != name:
                raise ProfileFormatError(f"{path}: line {lineno}: '{s}' does not close an open section")
            section.pop()
            continue
        if section and section[-1] == "point":
            items.append((lineno, s))
            continue
        if "=" in s:
            k, _, v = s.partition("=")
            target = header if section and section[-1] == "header" else spline
            target[k.strip()] = _value(v)
            continue
        raise ProfileFormatError(f"{path}: line {lineno} is neither 'key = value' nor a point row: {s[:60]!r}")
    if section:
        raise ProfileFormatError(f"{path}: section {section[-1]}.begin is never closed")
    if block is not None:
        pts = block[:, :3]
    elif not items:
        raise ProfileFormatError(f"{path}: no points between point.begin and point.end")
    else:
        pts = parse_rows(items, min_cols=2, max_cols=3, message=lambda lineno, s, _: (
            f"{path}: line {lineno} in point.begin…point.end is not 'y z [weight]': {s[:60]!r}"))
    weights = pts[:, 2] if pts.shape[1] > 2 else np.ones(len(pts))
    steps = [f"read SIMPACK profile: {len(pts)} points" + (f", {masked} rows masked with '%' skipped" if masked else "")]
    try:
        y, z, w, opt_steps, factor = apply_spline_options(pts[:, 0], pts[:, 1], weights, spline)
    except ProfileFormatError as exc:  # name the file
        raise ProfileFormatError(f"{path}: {exc}") from None
    steps += opt_steps
    kind = []
    typ = header.get("type")
    if isinstance(typ, float) and typ in (0.0, 1.0):
        k = "wheel" if typ == 1.0 else "rail"
        kind.append(Hint(k, "file", f"the SIMPACK header type = {int(typ)}"))
    elif typ is not None:
        raise ProfileFormatError(f"{path}: SIMPACK header type = {typ!r}; expected 0 (rail) or 1 (wheel)")
    ext = path.suffix.lower()
    if ext in (".prw", ".prr"):
        kind.append(Hint("wheel" if ext == ".prw" else "rail", "extension", f"the SIMPACK extension {ext}"))
    smoothing, why = None, ""
    sm = spline.get("approx.smooth")
    if isinstance(sm, float) and sm == 0.0:
        smoothing, why = 0.0, "SIMPACK approx.smooth = 0: the file asks for interpolation, no smoothing"
    elif "smoothing" in notes:
        text_, lineno = notes["smoothing"]
        smoothing = parse_smoothing(text_, f"{path}: line {lineno} '! smoothing: {text_}'")
        why = f"the comment '! smoothing: {text_}' (line {lineno}, written by wrprofile)"
        if sm is not None:
            why += f"; approx.smooth = {sm} not used (SIMPACK's own smoothing scale)"
    elif sm is not None:
        steps.append(f"approx.smooth = {sm} not used (SIMPACK's own smoothing scale); the strength is chosen "
                     "automatically (discrepancy principle)")
    side = None
    if "side" in notes:
        text_, lineno = notes["side"]
        if text_.lower() not in ("left", "right"):
            raise ProfileFormatError(f"{path}: line {lineno}: '! side: {text_}' must be left or right")
        side = Hint(text_.lower(), "file", f"the comment '! side: {text_.lower()}' of the SIMPACK file (line {lineno})")
    if np.any(w != 1.0):
        steps.append("point weights of the file ignored")
    units = None
    if factor is not None:
        units = Hint(repr(factor), "file", f"SIMPACK units.len.f = {spline['units.len.f']:g} per metre")
    fmt_y = Hint("field", "format", "the SIMPACK frame after its options (+y field side)")
    fmt_z = Hint("down", "format", "the SIMPACK frame (z down for wheels and rails)")
    comment = spline.get("comment", "")
    return RawProfile(
        name=path.stem,
        file=str(path),
        format="simpack",
        layout="SIMPACK spline file",
        u=y,
        v=z,
        axes=("y", "z"),
        kind=kind,
        format_y={"wheel": fmt_y, "rail": fmt_y},
        format_z={"wheel": fmt_z, "rail": fmt_z},
        units=units,
        steps=steps,
        source=str(comment),
        metadata={"header": header, "spline": spline},
        side=side,
        smoothing=smoothing,
        smoothing_reason=why,
        facts=facts,
    )


def _num(opts: dict, key: str, default=None):
    v = opts.get(key, default)
    if v is None:
        return None
    if not isinstance(v, float):
        raise ProfileFormatError(f"SIMPACK option {key} = {v!r} is not a number")
    return v


def apply_spline_options(y, z, w, opts: dict):
    """Apply SIMPACK spline options in the documented order (module docstring).

    Returns
    -------
    y, z, w : numpy.ndarray
        Processed points, still in the file's length units.
    steps : list of str
        One sentence per option that changed anything.
    factor : float or None
        Multiply by this to get millimetres (from ``units.len.f``), None when absent.
    """
    y, z, w = (np.array(a, dtype=float) for a in (y, z, w))
    steps: list[str] = []
    dmin = _num(opts, "point.dist.min")
    if dmin is not None and dmin >= 1e-12:
        keep = [0]
        for i in range(1, y.size):
            if abs(y[keep[-1]] - y[i]) > dmin:
                keep.append(i)
        if len(keep) < y.size:
            steps.append(f"SIMPACK point.dist.min = {dmin:g}: {y.size - len(keep)} points closer than that in y removed")
        y, z, w = y[keep], z[keep], w[keep]
    sy, sz = _num(opts, "shift.y", 0.0), _num(opts, "shift.z", 0.0)
    if sy or sz:
        y, z = y + sy, z + sz
        steps.append(f"SIMPACK shift.y = {sy:g}, shift.z = {sz:g} applied")
    rot = _num(opts, "rotate", 0.0)
    if rot:
        angf = _num(opts, "units.ang.f", 1.0) or 1.0
        a = rot / angf
        c, s = math.cos(a), math.sin(a)
        y, z = y * c - z * s, y * s + z * c
        steps.append(f"SIMPACK rotate = {rot:g} ({a:.9g} rad) applied about the origin")
    ylo, yhi = _num(opts, "bound.y.min"), _num(opts, "bound.y.max")
    if ylo is not None and yhi is not None and ylo < yhi:
        keep = (y >= ylo) & (y <= yhi)
        if not keep.all():
            steps.append(f"SIMPACK bound.y = [{ylo:g}, {yhi:g}]: {int((~keep).sum())} points outside removed")
        y, z, w = y[keep], z[keep], w[keep]
    zlo, zhi = _num(opts, "bound.z.min"), _num(opts, "bound.z.max")
    if zlo is not None and zhi is not None and zlo < zhi:
        clipped = (z < zlo) | (z > zhi)
        if clipped.any():
            steps.append(f"SIMPACK bound.z = [{zlo:g}, {zhi:g}]: {int(clipped.sum())} z values clipped")
        z = np.clip(z, zlo, zhi)
    if _num(opts, "mirror.y", 0.0) == 1.0:
        y = -y
        steps.append("SIMPACK mirror.y = 1: y -> -y")
    if _num(opts, "mirror.z", 0.0) == 1.0:
        z = -z
        steps.append("SIMPACK mirror.z = 1: z -> -z")
    if _num(opts, "inversion", 0.0) == 1.0:
        y, z, w = y[::-1], z[::-1], w[::-1]
        steps.append("SIMPACK inversion = 1: point order reversed")
    f = _num(opts, "units.len.f")
    factor = None
    if f is not None:
        if not (f > 0 and math.isfinite(f)):
            raise ProfileFormatError(f"SIMPACK units.len.f = {f!r} must be a positive number (1000 = mm)")
        factor = 1000.0 / f
    return y, z, w, steps, factor


def format_simpack(profile: Profile, file_name: str) -> str:
    """SIMPACK text of a canonical profile (options neutral, ``units.len.f = 1000``)."""
    typ = 1 if profile.kind == "wheel" else 0
    interpolated = profile.analytic or profile.smoothing == 0
    comment = one_line(f"{profile.name}: {profile.provenance.source}").replace("'", "`")
    lines = [
        "! SIMPACK rail-wheel profile written by wrprofile (canonical frame: +y field side, +z down, mm)",
        f"! File Name : {one_line(file_name)}",
    ]
    lines += [f"! side: {profile.side}"]
    lines += [f"! {t}" for t in fact_notes(profile)]
    if not interpolated and profile.smoothing is not None:
        lines += [f"! smoothing: {smoothing_text(profile)}"]
    lines += [f"! step: {one_line(s)}" for s in profile.provenance.steps]
    lines += [
        "header.begin",
        "  version = 1",
        f"  type    = {typ}                 ! 0=rail profile, 1=wheel profile",
        "header.end",
        "spline.begin",
        "  approx.smooth  = 0.0" if interpolated else
        "! approx.smooth not written: wrprofile smooths these points automatically (SIMPACK's own scale is unknown)",
        f"  comment        = '{comment}'",
        "  point.dist.min = 0.0",
        "  shift.y        = 0.0",
        "  shift.z        = 0.0",
        "  rotate         = 0.0",
        "  bound.y.min    = 1.0",
        "  bound.y.max    = 0.0",
        "  bound.z.min    = 1.0",
        "  bound.z.max    = 0.0",
        "  mirror.y       = 0",
        "  mirror.z       = 0",
        "  inversion      = 0",
        "  units.len.f    = 1000.0          ! values in mm",
        "  units.ang.f    = 1.0",
        "  point.begin",
    ]
    lines += [f"    {a:.10f}  {b:.10f}" for a, b in zip(profile.y, profile.z)]
    lines += ["  point.end", "spline.end", ""]
    return "\n".join(lines)
