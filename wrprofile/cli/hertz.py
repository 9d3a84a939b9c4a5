"""``wrprofile hertz``: Hertz contact patch and pressures (``docs/methods.md`` §5).

Two modes:

* **one contact** from its radii: ``--rx1-mm --ry1-mm [--rx2-mm] [--ry2-mm] --normal-force-n`` (radii in
  mm, convex positive, ``inf`` for straight; force in N; moduli in MPa);
* **along a wheel/rail pair**: the pair options (default S1002 on 60E1 at 1:40),
  ``--wheel-load-n N`` and ``--y=START:STOP:STEP``; writes one CSV row per shift (``-o``,
  atomically; stdout otherwise) with both wheels, the secondary points and a flag column
  per contact point.
"""

from __future__ import annotations

import json
import math

import numpy as np

from wrprofile.contact import FLANGE_ANGLE_THRESHOLD
from wrprofile.errors import HertzError

_HAND = ("rx1", "ry1", "normal_force")


def _finite_or_none(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _radius(text: str) -> float:
    import argparse

    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"radius {text!r} is not a number; give mm (convex positive, concave negative) or inf") from None


def register(sub) -> None:
    from wrprofile.cli._pair import add_pair_arguments
    from wrprofile.hertz import HERTZ_METHODS, LOAD_SHARING, STEEL_POISSON_RATIO, STEEL_YOUNG_MODULUS

    p = sub.add_parser(
        "hertz",
        help="Hertz contact ellipse and pressures: one contact from its radii, or along a wheel/rail pair",
        description="Hertz normal contact (docs/methods.md §5). One contact: --rx1-mm --ry1-mm [--rx2-mm] [--ry2-mm] --normal-force-n "
                    "(radii in mm, convex positive, concave negative, inf for straight; force in N). Along a "
                    "wheel/rail pair: the pair options with --wheel-load-n and --y=START:STOP:STEP write a CSV per shift.",
    )
    g = p.add_argument_group("one contact")
    g.add_argument("--rx1-mm", dest="rx1", type=_radius, metavar="MM", help="wheel radius in the rolling direction [mm]")
    g.add_argument("--ry1-mm", dest="ry1", type=_radius, metavar="MM", help="wheel lateral radius [mm], convex positive")
    g.add_argument("--rx2-mm", dest="rx2", type=_radius, default=math.inf, metavar="MM",
                   help="rail radius in the rolling direction [mm] (default inf: tangent track)")
    g.add_argument("--ry2-mm", dest="ry2", type=_radius, default=math.inf, metavar="MM", help="rail lateral radius [mm] (default inf)")
    g.add_argument("--normal-force-n", dest="normal_force", type=float, metavar="N", help="normal force [N]")
    m = p.add_argument_group("materials and method")
    m.add_argument("--young-wheel-mpa", dest="young_wheel", type=float, default=STEEL_YOUNG_MODULUS, metavar="MPA",
                   help=f"Young's modulus of the wheel [MPa] (default {STEEL_YOUNG_MODULUS:g})")
    m.add_argument("--young-rail-mpa", dest="young_rail", type=float, default=STEEL_YOUNG_MODULUS, metavar="MPA",
                   help=f"Young's modulus of the rail [MPa] (default {STEEL_YOUNG_MODULUS:g})")
    m.add_argument("--poisson", type=float, metavar="NU", help="Poisson's ratio of wheel and rail")
    m.add_argument("--poisson-wheel", type=float, metavar="NU",
                   help=f"Poisson's ratio of the wheel (default {STEEL_POISSON_RATIO:g})")
    m.add_argument("--poisson-rail", type=float, metavar="NU",
                   help=f"Poisson's ratio of the rail (default {STEEL_POISSON_RATIO:g})")
    m.add_argument("--method", choices=HERTZ_METHODS, default="table",
                   help="m, n from the table of docs/methods.md §5 interpolated log-log in tan(θ/2) (table, default; "
                        "docs/methods.md prescribes linear interpolation, which is up to 8 %% off between 10° and 20°), "
                        "the same table interpolated linearly in θ as docs/methods.md §5 says (table-linear), or the exact "
                        "elliptic-integral solution (exact)")
    m.add_argument("--friction", type=float, metavar="MU", help="friction coefficient: reports the available μN [N]")
    add_pair_arguments(p)
    s = p.add_argument_group("along a wheel/rail pair")
    s.add_argument("--wheel-load-n", dest="wheel_load", type=float, metavar="N", help="vertical wheel load Q of each wheel [N]; N = Q/cos γ")
    s.add_argument("--wheel-load-right-n", dest="wheel_load_right", type=float, metavar="N", help="vertical load of the right wheel if different [N]")
    s.add_argument("--flange-threshold-deg", type=float, default=math.degrees(FLANGE_ANGLE_THRESHOLD), metavar="DEG",
                   help="contact angle above which a point is flagged as flange contact [deg] (default 45)")
    s.add_argument("--curvature-tolerance", type=float, default=0.3,
                   help="admissible relative deviation of the undeformed gap at the patch edges from Hertz's "
                        "quadratic gap (default 0.3, about 10 %% in the patch size)")
    s.add_argument("--load-sharing", choices=LOAD_SHARING, default="full",
                   help="two-point contact: each point carries the full wheel load (default) or half of it")
    s.add_argument("--nan-invalid", action="store_true",
                   help="set flagged rows to NaN (default: keep the Hertz numbers where they can be computed; "
                        "the flag columns say why a row is outside Hertz's assumptions)")
    p.add_argument("-o", "--output", metavar="OUT.csv",
                   help="pair mode: the full table per shift, OUT.csv (plain CSV, metadata in OUT.csv.json), "
                        "OUT.parquet, or '-' for CSV on stdout (default: a summary on screen)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    from wrprofile.cli._output import add_renamed

    add_renamed(p, "--rx1", "--rx1-mm", "[mm]")
    add_renamed(p, "--ry1", "--ry1-mm", "[mm]")
    add_renamed(p, "--rx2", "--rx2-mm", "[mm]")
    add_renamed(p, "--ry2", "--ry2-mm", "[mm]")
    add_renamed(p, "--normal-force", "--normal-force-n", "[N]")
    add_renamed(p, "--young-wheel", "--young-wheel-mpa", "[MPa]")
    add_renamed(p, "--young-rail", "--young-rail-mpa", "[MPa]")
    add_renamed(p, "--wheel-load", "--wheel-load-n", "[N]")
    add_renamed(p, "--wheel-load-right", "--wheel-load-right-n", "[N]")
    p.set_defaults(func=run)


def _poisson(args) -> tuple[float, float]:
    from wrprofile.hertz import STEEL_POISSON_RATIO

    base = args.poisson if args.poisson is not None else STEEL_POISSON_RATIO
    pw = args.poisson_wheel if args.poisson_wheel is not None else base
    pr = args.poisson_rail if args.poisson_rail is not None else base
    return pw, pr


def _method_fields(method: str) -> dict:
    """``method`` (the option value) and ``method_description`` (what it computes)."""
    from wrprofile.hertz import HERTZ_METHOD_DESCRIPTIONS

    return {"method": method, "method_description": HERTZ_METHOD_DESCRIPTIONS[method]}


def _emit(data: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(data, indent=2, allow_nan=False))
        return
    for k, v in data.items():
        if k == "method_description":
            continue
        if k == "method" and "method_description" in data:
            v = data["method_description"]
        elif isinstance(v, float):
            v = f"{v:.6g}"
        print(f"{k}: {v}")


def run(args) -> int:
    hand = [getattr(args, k) is not None for k in _HAND]
    if args.wheel_load is not None:
        if any(hand):
            raise HertzError("give either the single-contact options (--rx1-mm, --ry1-mm, --normal-force-n) or --wheel-load-n "
                             "with the pair options, not both")
        return _run_pair(args)
    if not all(hand):
        missing = ", ".join(f"--{k.replace('_', '-')}" for k, h in zip(_HAND, hand) if not h)
        raise HertzError(f"missing {missing}: a single contact needs --rx1-mm, --ry1-mm and --normal-force-n "
                         "(or use --wheel-load-n with the pair options for the sweep)")
    return _run_hand(args)


def _run_hand(args) -> int:
    from wrprofile.hertz import hertz_contact

    pw, pr = _poisson(args)
    r = hertz_contact(
        args.normal_force, args.rx1, args.ry1, args.rx2, args.ry2,
        young_wheel_mpa=args.young_wheel, poisson_wheel=pw, young_rail_mpa=args.young_rail, poisson_rail=pr,
        method=args.method, friction=args.friction,
    )
    data = {
        "a_mm": float(r.a), "b_mm": float(r.b), "area_mm2": float(r.area),
        "p_mean_mpa": float(r.mean_pressure), "p_max_mpa": float(r.max_pressure),
        "theta_deg": math.degrees(float(r.hertz_angle)), "m": float(r.m), "n": float(r.n),
        "normal_force_n": float(r.normal_force),
        "curvature_sum_a_per_mm": float(r.curvature_sum_a), "curvature_sum_b_per_mm": float(r.curvature_sum_b),
        "combined_modulus_mpa": float(r.modulus), **_method_fields(r.method),
    }
    if args.friction is not None:
        data["friction"] = float(args.friction)
        data["tangential_force_available_n"] = float(r.tangential_force)
    _emit(data, args.json)
    return 0


def _run_pair(args) -> int:
    from wrprofile.cli._output import write_output, write_stdout_table
    from wrprofile.cli._pair import table_from_args
    from wrprofile.hertz import flag_reason, hertz_along_table

    pw, pr = _poisson(args)
    table = table_from_args(args)
    # flagged rows give one OutsideValidityWarning, printed by the CLI as one line
    res = hertz_along_table(
        table, args.wheel_load, wheel_load_right_n=args.wheel_load_right,
        young_wheel_mpa=args.young_wheel, poisson_wheel=pw, young_rail_mpa=args.young_rail, poisson_rail=pr,
        method=args.method, friction=args.friction, flange_threshold_rad=math.radians(args.flange_threshold_deg),
        curvature_tolerance=args.curvature_tolerance, load_sharing=args.load_sharing,
        invalid="nan" if args.nan_invalid else "keep",
    )
    columns = res.columns()
    summary = {"n_shifts": int(res.y.size), **_method_fields(res.method), "load_sharing": res.load_sharing,
               "flange_threshold_deg": args.flange_threshold_deg, "curvature_tolerance": args.curvature_tolerance}
    for name in ("left", "right", "secondary_left", "secondary_right"):
        r = res.point(name)
        reasons = flag_reason(r.flag)
        counts = {str(k): int(v) for k, v in zip(*np.unique(reasons, return_counts=True))}
        ok = r.flag == 0
        summary[name] = {
            "flags": counts,
            "p_max_valid_mpa": [_finite_or_none(np.min(r.max_pressure[ok])), _finite_or_none(np.max(r.max_pressure[ok]))]
            if ok.any() else None,
        }
    if args.output == "-":  # the wide table itself, plain CSV on stdout
        write_stdout_table(columns)
        return 0
    if args.output:
        written = write_output(columns, args.output, args, table="wrprofile hertz along a contact table",
                     setup=table.setup.describe() if table.setup is not None else None,
                     **{k: v for k, v in summary.items() if k != "n_shifts"})
        summary["output"] = args.output
    if args.json:
        print(json.dumps(summary, indent=2, allow_nan=False))
        return 0
    flagged = sum(int(np.count_nonzero(res.point(n).flag & ~1)) for n in ("left", "right"))
    if args.output:
        where = f"metadata in {written[1]}" if len(written) > 1 else "metadata inside"
        print(f"wrote {args.output} ({len(columns)} columns, {where}): "
              f"{res.y.size} shifts, {flagged} primary contact point(s) outside Hertz's validity "
              "(see the flag_*/reason_* columns)")
        print(f"method: {summary['method_description']}")
        return 0
    _print_pair_summary(res, summary, flagged, len(columns))
    return 0


def _print_pair_summary(res, summary: dict, flagged: int, n_columns: int) -> None:
    """The wide table summarised on screen: the primary points every 1 mm of shift."""
    from wrprofile.hertz import flag_reason

    print(f"Hertz along the pair: {res.y.size} shifts; method: {summary['method_description']}")
    print(f"{flagged} primary contact point(s) outside Hertz's validity")
    print(f"{'y [mm]':>7} {'a_L [mm]':>8} {'b_L [mm]':>8} {'p_max_L [MPa]':>13} {'flag_L':>20} "
          f"{'a_R [mm]':>8} {'b_R [mm]':>8} {'p_max_R [MPa]':>13} {'flag_R':>20}")
    from wrprofile.cli._output import rows_every_mm

    y = res.y
    left, right = res.point("left"), res.point("right")
    rl, rr = flag_reason(left.flag), flag_reason(right.flag)
    for i in rows_every_mm(y):
        print(f"{y[i]:7.2f} {left.a[i]:8.3f} {left.b[i]:8.3f} {left.max_pressure[i]:13.1f} "
              f"{str(rl[i]):>20} {right.a[i]:8.3f} {right.b[i]:8.3f} "
              f"{right.max_pressure[i]:13.1f} {str(rr[i]):>20}")
    print(f"all {n_columns} columns (secondary points, radii, flags): -o OUT.csv, -o OUT.parquet or -o - (stdout)")
