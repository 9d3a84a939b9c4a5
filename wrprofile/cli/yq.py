"""``wrprofile yq SIGNAL.csv``: EN 14363 / UIC 518 screening of a measured Y/Q signal (``docs/methods.md`` §6).

The file is a delimited text table (comma, semicolon, tab or blank separated; ``#`` lines
are comments) whose first non-comment line names the columns.  Recognised column names
(case-insensitive; exactly one of each kind):

==========  =====================================================================
kind        names (unit)
==========  =====================================================================
distance    ``distance_m``, ``s_m``, ``x_m`` (m); ``distance_mm`` (mm); ``distance_km`` (km)
time        ``time_s``, ``t_s``, ``time``, ``t`` (s)
speed       ``speed_kmh``, ``v_kmh`` (km/h); ``speed_ms``, ``v_ms``, ``speed_m_s`` (m/s)
Y           ``y_n``, ``y`` (N); ``y_kn`` (kN)
Q           ``q_n``, ``q`` (N); ``q_kn`` (kN)
==========  =====================================================================

Any other names are mapped with ``--y-column``, ``--q-column``, ``--distance-column``,
``--time-column`` and ``--speed-column``; the unit is read from the name when it carries
one (``Ylat [kN]``, ``Distance (m)``, ``Q_kN``), otherwise it is the kind's base unit
(N, m, s, km/h) and the summary says which unit was used.  A distance column, or a time
column with a speed column, is required (the 2 m moving mean is a window over distance:
``s = ∫ v dt`` for a time series).
"""

from __future__ import annotations

import json
import math
import re
import warnings
from pathlib import Path

from wrprofile.errors import OutsideValidityWarning, SignalError

#: kind -> {lower-case column name: factor to the unit screen_yq takes (m, s, m/s, N)}
COLUMNS: dict[str, dict[str, float]] = {
    "distance": {"distance_m": 1.0, "s_m": 1.0, "x_m": 1.0, "distance_mm": 1e-3, "distance_km": 1000.0},
    "time": {"time_s": 1.0, "t_s": 1.0, "time": 1.0, "t": 1.0},
    "speed": {"speed_kmh": 1 / 3.6, "v_kmh": 1 / 3.6, "speed_ms": 1.0, "v_ms": 1.0, "speed_m_s": 1.0},
    "y": {"y_n": 1.0, "y": 1.0, "y_kn": 1000.0},
    "q": {"q_n": 1.0, "q": 1.0, "q_kn": 1000.0},
}
#: kind -> {unit spelling: factor to the unit screen_yq takes} for mapped columns.
UNITS: dict[str, dict[str, float]] = {
    "distance": {"m": 1.0, "mm": 1e-3, "km": 1000.0},
    "time": {"s": 1.0, "ms": 1e-3},
    "speed": {"km/h": 1 / 3.6, "kmh": 1 / 3.6, "kph": 1 / 3.6, "m/s": 1.0, "ms": 1.0, "m_s": 1.0},
    "y": {"n": 1.0, "kn": 1000.0},
    "q": {"n": 1.0, "kn": 1000.0},
}
#: The unit a mapped column without a unit in its name is taken in.
BASE_UNITS = {"distance": "m", "time": "s", "speed": "km/h", "y": "N", "q": "N"}
_KINDS = ("distance", "time", "speed", "y", "q")


def register(sub) -> None:
    p = sub.add_parser(
        "yq",
        help="EN 14363 / UIC 518 screening of a measured Y/Q signal (2 m moving mean over distance)",
        description="Screen a measured wheel-force signal (docs/methods.md 6): the 2 m moving mean of Y/Q over "
                    "distance, its maximum D against 0.8 (curves R >= 300 m), the raw peak and the distance and "
                    "duration above a threshold, reported separately. Columns: distance_m (or time_s with "
                    "speed_kmh/speed_ms), Y_N (or y, Y_kN), Q_N (or q, Q_kN); other names with --y-column, "
                    "--q-column, --distance-column or --time-column (unit from the name, e.g. 'Ylat [kN]').",
    )
    p.add_argument("signal", metavar="SIGNAL.csv", help="the signal file")
    m = p.add_argument_group("column mapping (the unit is read from the name, e.g. 'Ylat [kN]'; else N, m, s, km/h)")
    m.add_argument("--y-column", metavar="NAME", help="column of the lateral force Y")
    m.add_argument("--q-column", metavar="NAME", help="column of the vertical force Q")
    m.add_argument("--distance-column", metavar="NAME", help="column of the distance along the track")
    m.add_argument("--time-column", metavar="NAME", help="column of the time (needs a speed column)")
    m.add_argument("--speed-column", metavar="NAME", help="column of the running speed")
    p.add_argument("--window-m", type=float, default=2.0, help="moving-mean window [m] (default 2)")
    p.add_argument("--limit", type=float, default=0.8, help="limit of the moving-mean maximum D (default 0.8)")
    p.add_argument("--threshold", type=float,
                   help="threshold for the distance and duration above it (default: the limit)")
    p.add_argument("--absolute", action="store_true", help="screen |Y|/Q instead of the signed ratio")
    p.add_argument("--curve-radius-m", type=float, metavar="M",
                   help="curve radius of the test zone [m]: a warning if the 0.8 limit (R >= 300 m) does not apply")
    p.add_argument("-o", "--output", metavar="OUT.csv",
                   help="write the processed signal (distance_m, time_s, yq, yq_mean): OUT.csv (plain CSV, the "
                        "results in OUT.csv.json) or OUT.parquet (atomic)")
    p.add_argument("--strict", action="store_true", help="exit with status 1 when the screening fails")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    from wrprofile.cli._output import add_renamed

    add_renamed(p, "--window", "--window-m", "[m]")
    add_renamed(p, "--curve-radius", "--curve-radius-m", "[m]")
    p.set_defaults(func=run)


def _split(line: str, sep: str | None) -> list[str]:
    return [c.strip() for c in (line.split(sep) if sep else line.split())]


def unit_in_name(name: str, kind: str) -> tuple[str | None, float | None]:
    """The unit a column name carries (``Ylat [kN]``, ``Distance (m)``, ``Q_kN``) for ``kind``:
    ``(unit, factor)``, or ``(None, None)`` when it names none."""
    m = re.search(r"[\[(]\s*([^\])]+?)\s*[\])]\s*$", name) or re.search(r"_([A-Za-z/]+)$", name.strip())
    if m:
        unit = m.group(1).strip().lower()
        if unit in UNITS[kind]:
            return m.group(1).strip(), UNITS[kind][unit]
    return None, None


def read_signal(path, mapping: dict[str, str] | None = None) -> tuple[dict[str, "object"], dict[str, str]]:
    """Read a signal file: ``({kind: array in m, s, m/s, N}, {kind: "column (unit)"})``.

    Parameters
    ----------
    path : path-like
    mapping : dict, optional
        kind (``"y"``, ``"q"``, ``"distance"``, ``"time"``, ``"speed"``) -> column name,
        for names that are not recognised by themselves.

    Raises
    ------
    SignalError
        Empty file, unknown, missing or repeated columns, non-numeric values (with the line number).
    """
    import numpy as np

    path = Path(path)
    mapping = {k: v for k, v in (mapping or {}).items() if v is not None}
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise SignalError(f"{path}: not a text file (expected a CSV table of the signal)") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines()) if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise SignalError(f"{path}: no data (expected a header line and rows)")
    header_no, header = lines[0]
    sep = next((s for s in (",", ";", "\t") if s in header), None)
    names = _split(header, sep)
    found: dict[str, tuple[int, str, float]] = {}
    mapped_names = {v.strip().lower(): k for k, v in mapping.items()}
    for kind, col in mapping.items():
        hits = [j for j, n in enumerate(names) if n.strip().lower() == col.strip().lower()]
        if not hits:
            raise SignalError(f"{path}: --{kind}-column {col!r} is not a column; the columns are {names}")
        unit, factor = unit_in_name(names[hits[0]], kind)
        if unit is None:
            unit, factor = BASE_UNITS[kind], UNITS[kind][BASE_UNITS[kind].lower()]
        found[kind] = (hits[0], f"{names[hits[0]]} ({unit})", factor)
    for j, name in enumerate(names):
        key = re.sub(r"\s+", "", name).lower()
        if name.strip().lower() in mapped_names:
            continue
        for kind, options in COLUMNS.items():
            if key in options and kind not in mapping:
                if kind in found:
                    raise SignalError(f"{path}: columns {found[kind][1]!r} and {name!r} are both {kind}; keep one "
                                      f"or choose with --{kind}-column")
                found[kind] = (j, name, options[key])
    for kind in ("y", "q"):
        if kind not in found:
            raise SignalError(
                f"{path}: no {kind.upper()} column in {names}; name it "
                + " or ".join(repr(n) for n in COLUMNS[kind]) + f", or map it with --{kind}-column NAME"
            )
    rows = []
    for no, ln in lines[1:]:
        cells = _split(ln, sep)
        if len(cells) != len(names):
            raise SignalError(f"{path}:{no}: {len(cells)} values for {len(names)} columns")
        try:
            rows.append([float(cells[j]) for j, _, _ in found.values()])
        except ValueError:
            raise SignalError(f"{path}:{no}: a value is not a number: {ln.strip()!r}") from None
    if not rows:
        raise SignalError(f"{path}: a header but no data rows")
    data = np.array(rows, dtype=float)
    out = {kind: data[:, k] * factor for k, (kind, (_, _, factor)) in enumerate(found.items())}
    used = {kind: name for kind, (_, name, _) in found.items()}
    return out, used


def _none(v):
    v = float(v)
    return v if math.isfinite(v) else None


def run(args) -> int:
    from wrprofile.derailment import screen_yq

    if args.curve_radius_m is not None and args.curve_radius_m < 300:
        warnings.warn(
            f"curve radius {args.curve_radius_m:g} m < 300 m: the 0.8 limit of docs/methods.md §6 is for R >= 300 m; "
            "give the limit that applies with --limit",
            OutsideValidityWarning, stacklevel=1,
        )
    if not (math.isfinite(args.window_m) and args.window_m > 0):
        raise SignalError(f"--window-m {args.window_m}: it must be positive (EN 14363: 2 m)")
    sig, used = read_signal(args.signal, {k: getattr(args, f"{k}_column") for k in _KINDS})
    try:
        res = screen_yq(
            sig["y"], sig["q"], distance_m=sig.get("distance"), time_s=sig.get("time"), speed_ms=sig.get("speed"),
            window_m=args.window_m, limit=args.limit, threshold=args.threshold, absolute=args.absolute,
        )
    except SignalError as exc:  # the signal's own defects: name the file
        if str(exc).startswith(str(args.signal)):
            raise
        raise SignalError(f"{args.signal}: {exc}") from None
    data = {
        "signal": str(args.signal), "columns": used, "n_samples": int(res.yq.size),
        "length_m": res.length_m,
        "ratio": "|Y|/Q" if args.absolute else "Y/Q",
        **res.as_dict(),
    }
    data["raw_duration_above_s"] = _none(res.raw_duration_above_s)
    data["mean_duration_above_s"] = _none(res.mean_duration_above_s)
    if args.output:
        from wrprofile.cli._output import write_output

        write_output(res.to_dataframe(), args.output, args, **data)
    if args.output:
        data["output"] = args.output
    if args.json:
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        for k, v in data.items():
            if isinstance(v, bool):
                v = "yes" if v else "no"
            elif isinstance(v, float):
                v = f"{v:.6g}"
            elif v is None:
                v = "n/a (no time axis)" if k.endswith("_s") else "n/a"
            elif isinstance(v, dict):
                v = ", ".join(f"{a} = {b}" for a, b in v.items())
            print(f"{k}: {v}")
    return 1 if (args.strict and not res.passed) else 0
