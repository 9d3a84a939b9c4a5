"""``wrprofile curving``: lateral shift for pure rolling in a curve (``docs/methods.md`` §4).

* With ``--conicity``: the linear formula ``y_R = r0 e0 / (λ R)`` (``--r0``, ``--e0-mm`` in mm).
* Without it: the wheel/rail pair options (default S1002 on 60E1 at 1:40); the equation
  ``Δr(y_R) = 2 r0 e0 / R`` is solved on the computed Δr function with its jumps, and the
  smallest radius negotiable in pure rolling before flange contact is reported.

Every option and output name carries its unit: ``--curve-radius-m 500`` is 500 m; ``--r0``,
``--e0-mm`` and the pair options are in mm.  The old ``--curve-radius`` (mm) is refused.
Without ``--json`` the result is printed as a table, one row per curve radius.
"""

from __future__ import annotations

import json
import math

from wrprofile.contact import FLANGE_ANGLE_THRESHOLD
from wrprofile.errors import SetupError


def register(sub) -> None:
    from wrprofile.cli._pair import add_pair_arguments
    from wrprofile.curving import OUTER_RAILS

    p = sub.add_parser(
        "curving",
        help="lateral shift for pure rolling in a curve; smallest radius in pure rolling before flange contact",
        description="Pure rolling in a curve (docs/methods.md §4). With --conicity: y_R = r0 e0 / (conicity R). Without: "
                    "solved on the Δr function of the wheel/rail pair (default S1002 on 60E1 at 1:40), with "
                    "the smallest radius negotiable before flange contact. Curve radii in m (--curve-radius-m 500); "
                    "the other lengths in mm.",
    )
    p.add_argument("--curve-radius-m", type=float, nargs="+", metavar="M", help="curve radius or radii [m]")
    p.add_argument("--conicity", type=float, help="constant conicity λ (Δr = 2 λ y) for the linear formula [-]")
    p.add_argument("--e0-mm", dest="e0", type=float,
                   help="half distance between the nominal contact points [mm] (default 750; with the pair "
                        "options it follows from --flange-back and --taping-offset)")
    p.add_argument("--outer-rail", choices=OUTER_RAILS, default="right",
                   help="rail on the outside of the curve (default right: the wheelset moves to y > 0)")
    p.add_argument("--flange-threshold-deg", type=float, default=math.degrees(FLANGE_ANGLE_THRESHOLD), metavar="DEG",
                   help="contact angle at which flange contact starts [deg] (default 45)")
    add_pair_arguments(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    from wrprofile.cli._output import add_renamed

    add_renamed(p, "--e0", "--e0-mm", "[mm]")
    add_renamed(p, "--curve-radius", "--curve-radius-m", "[m] (it was in mm: 500000 is now 500)")
    p.set_defaults(func=run)


def _radii(args) -> list[float]:
    """The curve radii [mm] (the core's unit) from ``--curve-radius-m``."""
    if not args.curve_radius_m:
        raise SetupError("missing --curve-radius-m [m], e.g. --curve-radius-m 500")
    return [1000.0 * r for r in args.curve_radius_m]


def _none(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _pack(values: list, single: bool):
    return values[0] if single else values


def run(args) -> int:
    from wrprofile.curving import (
        curving_from_table,
        lateral_shift_linear,
        required_rolling_radius_difference,
    )

    radii = _radii(args)
    single = len(radii) == 1
    if args.conicity is not None:
        from wrprofile.cli.conicity import changed_pair_options

        clash = changed_pair_options(args, allowed=("r0",))
        if args.flange_threshold_deg != 45.0:
            clash.append("--flange-threshold-deg")
        if clash:
            raise SetupError(f"--conicity gives the linear formula; {', '.join(clash)} cannot be used with it: use "
                             "either --conicity (with --r0, --e0-mm) or the pair options")
        r0 = args.r0 if args.r0 is not None else 460.0
        e0 = args.e0 if args.e0 is not None else 750.0
        from wrprofile.errors import ConicityError

        if not (math.isfinite(args.conicity) and args.conicity > 0):
            raise ConicityError(f"--conicity {args.conicity}: it must be positive (e.g. 0.05)")
        shift = [float(v) for v in lateral_shift_linear(args.conicity, r0, e0, radii)]
        req = [float(v) for v in required_rolling_radius_difference(r0, e0, radii)]
        sign = 1.0 if args.outer_rail == "right" else -1.0
        data = {
            "method": "linear (y_R = r0 e0 / (conicity R), docs/methods.md §4)",
            "curve_radius_m": _pack([r / 1000.0 for r in radii], single),
            "r0_mm": r0, "e0_mm": e0, "conicity": args.conicity, "outer_rail": args.outer_rail,
            "delta_r_required_mm": _pack(req, single),
            "lateral_shift_mm": _pack([sign * v for v in shift], single),
        }
    else:
        if args.e0 is not None:
            raise SetupError("--e0-mm applies to the linear formula only; with the pair options e0 follows from "
                             "--flange-back and --taping-offset")
        from wrprofile.cli._pair import table_from_args

        table = table_from_args(args)
        res = curving_from_table(table, radii, outer_rail=args.outer_rail,
                                 flange_threshold_rad=math.radians(args.flange_threshold_deg))
        data = {
            "method": "nonlinear (Δr(y_R) = 2 r0 e0 / R on the contact table, docs/methods.md §4)",
            "curve_radius_m": _pack([r / 1000.0 for r in radii], single),
            "r0_mm": res.r0, "e0_mm": res.e0, "outer_rail": res.outer_rail,
            "delta_r_required_mm": _pack([float(v) for v in res.delta_r_required], single),
            "lateral_shift_mm": _pack([_none(v) for v in res.lateral_shift], single),
            "reached_by_jump": _pack([bool(v) for v in res.reached_by_jump], single),
            "status": _pack([str(v) for v in res.status], single),
            "needs_flange": _pack([bool(v) for v in res.needs_flange], single),
            "flange_contact_y_mm": _none(res.flange_contact_y),
            "flange_threshold_deg": args.flange_threshold_deg,
            "delta_r_before_flange_mm": _none(res.delta_r_before_flange),
            "min_radius_pure_rolling_m": _none(res.min_radius_pure_rolling / 1000.0),
            "shift_range_mm": [float(table.y[0]), float(table.y[-1])],
        }
    if args.json:
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        _print_table(data, single)
    return 0


#: Per-radius columns of the printed table: key, header, format.
_TABLE = (
    ("curve_radius_m", "R [m]", "{:>10.6g}"),
    ("delta_r_required_mm", "Δr_req [mm]", "{:>11.5f}"),
    ("lateral_shift_mm", "y_R [mm]", "{:>9.4f}"),
    ("reached_by_jump", "by jump", "{!s:>7}"),
    ("needs_flange", "flange", "{!s:>6}"),
    ("status", "status", "{!s:<}"),
)


def _print_table(data: dict, single: bool) -> None:
    """The scalars as ``name: value`` lines, then one table row per curve radius."""
    per_radius = [k for k, _, _ in _TABLE if k in data]
    for k, v in data.items():
        if k not in per_radius:
            print(f"{k}: {v:.6g}" if isinstance(v, float) else f"{k}: {v}")
    columns = [(k, h, f) for k, h, f in _TABLE if k in data]
    rows = [data[k] if not single else [data[k]] for k, _, _ in columns]
    widths = [max(len(h), len(f.format(1.0 if "f}" in f or "g}" in f else "x"))) for _, h, f in columns]
    print("  ".join(h.rjust(w) for (_, h, _), w in zip(columns, widths)))
    for values in zip(*rows):
        cells = []
        for (k, h, f), w, v in zip(columns, widths, values):
            cells.append("n/a".rjust(w) if v is None else f.format(v).rjust(w))
        print("  ".join(cells))
