"""``wrprofile curving``: lateral shift for pure rolling in a curve (``methods.md`` §4).

* With ``--conicity``: the linear formula ``y_R = r0 e0 / (λ R)`` (``--r0``, ``--e0`` in mm).
* Without it: the wheel/rail pair options (default S1002 on 60E1 at 1:40); the equation
  ``Δr(y_R) = 2 r0 e0 / R`` is solved on the computed Δr function with its jumps, and the
  smallest radius negotiable in pure rolling before flange contact is reported.

Lengths in mm (``--curve-radius 500000`` is 500 m), unless the option name says m.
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
        description="Pure rolling in a curve (methods.md 4). With --conicity: y_R = r0 e0 / (conicity R). Without: "
                    "solved on the Δr function of the wheel/rail pair (default S1002 on 60E1 at 1:40), with "
                    "the smallest radius negotiable before flange contact. Lengths in mm (--curve-radius 500000 "
                    "= 500 m) unless the option name says m.",
    )
    p.add_argument("--curve-radius", type=float, nargs="+", metavar="MM", help="curve radius or radii [mm]")
    p.add_argument("--curve-radius-m", type=float, nargs="+", metavar="M", help="curve radius or radii [m]")
    p.add_argument("--conicity", type=float, help="constant conicity λ (Δr = 2 λ y) for the linear formula [-]")
    p.add_argument("--e0", type=float,
                   help="half distance between the nominal contact points [mm] (default 750; with the pair "
                        "options it follows from --flange-back and --taping-offset)")
    p.add_argument("--outer-rail", choices=OUTER_RAILS, default="right",
                   help="rail on the outside of the curve (default right: the wheelset moves to y > 0)")
    p.add_argument("--flange-threshold-deg", type=float, default=math.degrees(FLANGE_ANGLE_THRESHOLD), metavar="DEG",
                   help="contact angle at which flange contact starts [deg] (default 45)")
    add_pair_arguments(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)


def _radii(args) -> list[float]:
    if args.curve_radius and args.curve_radius_m:
        raise SetupError("give the curve radius once: --curve-radius [mm] or --curve-radius-m [m]")
    if args.curve_radius:
        return list(args.curve_radius)
    if args.curve_radius_m:
        return [1000.0 * r for r in args.curve_radius_m]
    raise SetupError("missing --curve-radius [mm] (or --curve-radius-m [m]), e.g. --curve-radius 500000 for 500 m")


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
                             "either --conicity (with --r0, --e0) or the pair options")
        r0 = args.r0 if args.r0 is not None else 460.0
        e0 = args.e0 if args.e0 is not None else 750.0
        from wrprofile.errors import ConicityError

        if not (math.isfinite(args.conicity) and args.conicity > 0):
            raise ConicityError(f"--conicity {args.conicity}: it must be positive (e.g. 0.05)")
        shift = [float(v) for v in lateral_shift_linear(args.conicity, r0, e0, radii)]
        req = [float(v) for v in required_rolling_radius_difference(r0, e0, radii)]
        sign = 1.0 if args.outer_rail == "right" else -1.0
        data = {
            "method": "linear (y_R = r0 e0 / (conicity R), methods.md 4)",
            "curve_radius_mm": _pack(radii, single),
            "r0_mm": r0, "e0_mm": e0, "conicity": args.conicity, "outer_rail": args.outer_rail,
            "delta_r_required_mm": _pack(req, single),
            "lateral_shift_mm": _pack([sign * v for v in shift], single),
        }
    else:
        if args.e0 is not None:
            raise SetupError("--e0 applies to the linear formula only; with the pair options e0 follows from "
                             "--flange-back and --taping-offset")
        from wrprofile.cli._pair import table_from_args

        table = table_from_args(args)
        res = curving_from_table(table, radii, outer_rail=args.outer_rail,
                                 flange_threshold=math.radians(args.flange_threshold_deg))
        data = {
            "method": "nonlinear (Δr(y_R) = 2 r0 e0 / R on the contact table, methods.md 4)",
            "curve_radius_mm": _pack(radii, single),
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
        for k, v in data.items():
            print(f"{k}: {v:.6g}" if isinstance(v, float) else f"{k}: {v}")
    return 0
