"""GENSYS KPF profiles: ``.wheel`` and ``.rail``, plain ``Y Z`` columns (``docs/formats.md`` §3.4).

``#`` starts a comment.  Source: gensys.se/doc_html/kpf.html and kpf_kpf.html: "Positive
direction for the Y-coordinate is toward the center of the track for both wheels.
Positive direction for the Z-coordinate is downwards. The origin … at the Nominal Running
Circle."  Rails (``uic60i00.rail``, the KPF_ROT manual): ``Z`` down, ``Y`` towards the track
centre; with ADJUST_ZERO the origin lies on the rail top, 32.5 mm field-side of the gauge
point.  So ``y = -Y``, ``z = Z`` for both kinds; the shape test checks it.  The format is
recognised by the extension (or ``fmt="kpf"``): its content is indistinguishable from
plain columns.

Writing (:func:`format_kpf`): ``Y = -y``, ``Z = z`` in order of increasing ``Y`` (the
manual's example starts at the field side of a wheel), ``#`` comment header, 10 decimals.
Comment lines carry what KPF has no field for, and are read back: ``# side: left|right``,
``# smoothing: auto|gcv|VALUE`` (``0.0`` for an interpolated or analytic profile) and one
``# fact NAME: VALUE`` per header fact of the profile (identifiers, wheel diameter,
``measured_at``; :attr:`wrprofile.profile.Provenance.facts`).
The lateral origin is the canonical one (taping line / head centre line as aligned), not
GENSYS's ADJUST_ZERO position.
"""

from __future__ import annotations

from pathlib import Path

from wrprofile.convention import Hint
from wrprofile.errors import ProfileFormatError
from wrprofile.io._raw import (RawProfile, fact_from_note, fact_notes, head_lines, numeric_block, one_line,
                               parse_rows, parse_smoothing, smoothing_text)
from wrprofile.profile import Profile

__all__ = ["parse_kpf_text", "format_kpf"]


def parse_kpf_text(text: str, path: Path) -> RawProfile:
    """Parse a KPF ``.wheel``/``.rail`` file.

    Raises
    ------
    ProfileFormatError
    """
    items = []
    comments = []
    notes: dict = {}  # "# side: left" / "# smoothing: 0.0" comment lines written by wrprofile
    facts: dict = {}  # "# fact stock: Talent" lines: the header facts of the profile's source
    head, offset, _ = head_lines(text, lambda ln: not ln.partition("#")[0].strip())
    block = numeric_block(text[offset:]) if offset < len(text) else None  # the fast path: only rows of numbers
    lines = [ln for _, ln in head] if block is not None else text.splitlines()
    for lineno, ln in enumerate(lines, start=1):
        body, _, comment = ln.partition("#")
        if comment.strip():
            comments.append(comment.strip())
            k, sep, v = comment.partition(":")
            if not body.strip() and sep and k.strip().lower() in ("side", "smoothing"):
                notes[k.strip().lower()] = (v.strip(), lineno)
            elif not body.strip() and sep and (fact := fact_from_note(k, v)) is not None:
                facts.setdefault(*fact)
        s = body.strip()
        if s:
            items.append((lineno, s))
    if block is not None:
        rows = data = block[:, :2]
    elif not items:
        raise ProfileFormatError(f"{path}: no 'Y Z' rows in the KPF file")
    else:
        rows = data = parse_rows(items, min_cols=2, max_cols=2,
                                 message=lambda lineno, s, _: f"{path}: line {lineno} is not a 'Y Z' row: {s[:60]!r}")
    ext = path.suffix.lower()
    kind = []
    if ext in (".wheel", ".rail"):
        k = ext[1:]
        kind.append(Hint(k, "extension", f"the GENSYS KPF extension {ext}"))
    side = smoothing = None
    why = ""
    if "side" in notes:
        v, lineno = notes["side"]
        if v.lower() not in ("left", "right"):
            raise ProfileFormatError(f"{path}: line {lineno}: '# side: {v}' must be left or right")
        side = Hint(v.lower(), "file", f"the comment '# side: {v.lower()}' of the KPF file (line {lineno})")
    if "smoothing" in notes:
        v, lineno = notes["smoothing"]
        smoothing = parse_smoothing(v, f"{path}: line {lineno} '# smoothing: {v}'")
        why = f"the comment '# smoothing: {v}' of the KPF file (line {lineno}, written by wrprofile)"
    fy = Hint("track", "format", "the GENSYS KPF convention (+Y towards the track centre)")
    fz = Hint("down", "format", "the GENSYS KPF convention (+Z downwards)")
    return RawProfile(
        name=path.stem,
        file=str(path),
        format="kpf",
        layout="GENSYS KPF two-column file",
        u=data[:, 0],
        v=data[:, 1],
        axes=("Y", "Z"),
        kind=kind,
        format_y={"wheel": fy, "rail": fy},
        format_z={"wheel": fz, "rail": fz},
        units=Hint("mm", "format", "GENSYS KPF files are in millimetres"),
        steps=[f"read GENSYS KPF file: {len(rows)} points"],
        source="; ".join(comments[:3]),
        metadata={"comments": comments},
        side=side,
        smoothing=smoothing,
        smoothing_reason=why,
        facts=facts,
    )


def format_kpf(profile: Profile, file_name: str) -> str:
    """KPF text of a canonical profile: ``Y = -y``, ``Z = z``, increasing ``Y``."""
    what = "wheel: origin at the nominal running circle" if profile.kind == "wheel" else "rail: origin as aligned"
    head = [
        one_line(f"# {file_name}: {profile.name} written by wrprofile (GENSYS KPF, {what})"),
        "# Y positive towards the track centre, Z positive downwards, mm",
        one_line(f"# source: {profile.provenance.source}"),
        f"# side: {profile.side}",
        f"# smoothing: {smoothing_text(profile)}",
    ]
    head += [f"# {t}" for t in fact_notes(profile)]
    head += [f"# step: {one_line(s)}" for s in profile.provenance.steps]
    Y, Z = -profile.y[::-1], profile.z[::-1]
    rows = [f"{a:.10f} {b:.10f}" for a, b in zip(Y, Z)]
    return "\n".join(head + rows) + "\n"
