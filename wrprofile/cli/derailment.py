"""``wrprofile derailment``: Nadal and Weinstock flange-climbing limits and the axle check (``docs/methods.md`` §6).

The flange angle comes from ``--flange-angle-deg`` [deg] or from a wheel profile
(``--flange-angle-from`` W: the profile's maximum flank angle).  With ``--y-flanging-n``
and ``--q-flanging-n`` [N] (and optionally ``--y-other-n``/``--q-other-n`` of the other wheel)
the measured forces are checked.  ``--table`` prints the β × μ table instead.
"""

from __future__ import annotations

import json
import math

from wrprofile.errors import SetupError


def register(sub) -> None:
    p = sub.add_parser(
        "derailment",
        help="Nadal and Weinstock flange-climbing limits, the axle check of measured Y and Q, the β×μ table",
        description="Flange climbing (docs/methods.md §6): Nadal (tan β − μ)/(1 + μ tan β) and Weinstock Nadal + μ; "
                    "with measured wheel forces [N] the Y/Q of the flanging wheel and the axle sum "
                    "|Yf/Qf| + |Yn/Qn| are checked. Angles in degrees at this edge.",
    )
    p.add_argument("--flange-angle-deg", dest="flange_angle", type=float, metavar="DEG",
                   help="flange angle β, the flange contact tangent to the horizontal [deg] (S1002: 70)")
    p.add_argument("--flange-angle-from", metavar="W",
                   help="take β as the maximum flank angle of this wheel profile (file or standard name)")
    p.add_argument("--friction", type=float, metavar="MU", help="friction coefficient at the flange μ [-], 0 to 1")
    p.add_argument("--y-flanging-n", dest="y_flanging", type=float, metavar="N", help="lateral force of the flanging wheel [N]")
    p.add_argument("--q-flanging-n", dest="q_flanging", type=float, metavar="N", help="vertical force of the flanging wheel [N]")
    p.add_argument("--y-other-n", dest="y_other", type=float, metavar="N", help="lateral force of the other wheel [N]")
    p.add_argument("--q-other-n", dest="q_other", type=float, metavar="N", help="vertical force of the other wheel [N]")
    p.add_argument("--table", action="store_true",
                   help="print the Nadal and Weinstock limits for β = 20…80° (5° steps) and μ = 0.1…0.5 (0.05 steps)")
    p.add_argument("--strict", action="store_true", help="exit with status 1 when a limit is exceeded")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    from wrprofile.cli._output import add_renamed

    add_renamed(p, "--flange-angle", "--flange-angle-deg", "[deg]")
    add_renamed(p, "--y-flanging", "--y-flanging-n", "[N]")
    add_renamed(p, "--q-flanging", "--q-flanging-n", "[N]")
    add_renamed(p, "--y-other", "--y-other-n", "[N]")
    add_renamed(p, "--q-other", "--q-other-n", "[N]")
    p.set_defaults(func=run)


def _flange_angle(args) -> tuple[float, str]:
    if args.flange_angle is not None and args.flange_angle_from is not None:
        raise SetupError("give the flange angle once: --flange-angle-deg DEG or --flange-angle-from WHEEL")
    if args.flange_angle is not None:
        return math.radians(args.flange_angle), "given"
    if args.flange_angle_from is not None:
        from wrprofile.cli._pair import load_pair_profile
        from wrprofile.derailment import flange_angle_from_profile

        wheel = load_pair_profile(args.flange_angle_from, "wheel", "right")
        return flange_angle_from_profile(wheel), f"maximum flank angle of {wheel.label}"
    raise SetupError("missing --flange-angle-deg DEG (or --flange-angle-from WHEEL), e.g. --flange-angle-deg 70")


def _table(args) -> int:
    from wrprofile.derailment import NO_LATERAL_HOLD_NOTE, limit_table

    t = limit_table()
    marked = t.holds_no_lateral_force
    if args.json:
        rows = t.to_dataframe().to_dict(orient="records")
        for r in rows:
            r["holds_no_lateral_force"] = bool(r["holds_no_lateral_force"])
        out = {"rows": rows}
        if marked.any():
            out["note"] = f"rows with holds_no_lateral_force: {NO_LATERAL_HOLD_NOTE}"
        print(json.dumps(out, indent=2, allow_nan=False))
        return 0
    mus = list(t.friction)
    for name, values in (("Nadal limit (Y/Q)", t.nadal), ("Weinstock limit (axle sum)", t.weinstock)):
        print(f"{name}; rows β [deg], columns μ")
        print("β\\μ   " + " ".join(f"{m:8.2f}" for m in mus))
        for i, b in enumerate(t.flange_angle):
            cells = (f"{v:7.3f}" + ("*" if marked[i, j] else " ") for j, v in enumerate(values[i]))
            print(f"{math.degrees(b):5.1f} " + " ".join(cells))
        print()
    if marked.any():
        print(f"* {NO_LATERAL_HOLD_NOTE}")
    return 0


def run(args) -> int:
    from wrprofile.derailment import (
        NO_LATERAL_HOLD_NOTE,
        check_axle,
        holds_no_lateral_force,
        nadal_limit,
        weinstock_limit,
    )

    if args.table:
        return _table(args)
    beta, beta_source = _flange_angle(args)
    if args.friction is None:
        raise SetupError("missing --friction MU (the friction coefficient at the flange, e.g. 0.35)")
    mu = args.friction
    data = {
        "flange_angle_deg": math.degrees(beta), "flange_angle_source": beta_source, "friction": mu,
        "nadal_limit": float(nadal_limit(beta, mu)), "weinstock_limit": float(weinstock_limit(beta, mu)),
    }
    if bool(holds_no_lateral_force(beta, mu)):
        data["note"] = f"{NO_LATERAL_HOLD_NOTE}: atan μ = {math.degrees(math.atan(mu)):.1f}° ≥ β"
    exceeded = False
    forces = (args.y_flanging, args.q_flanging)
    other = (args.y_other, args.q_other)
    if any(v is not None for v in forces + other):
        if None in forces:
            raise SetupError("the axle check needs both --y-flanging-n and --q-flanging-n [N]")
        if (args.y_other is None) != (args.q_other is None):
            raise SetupError("give both --y-other-n and --q-other-n [N] (the non-flanging wheel) or neither")
        c = check_axle(args.y_flanging, args.q_flanging, args.y_other, args.q_other, flange_angle_rad=beta, friction=mu)
        data["yq_flanging"] = float(c.yq_flanging)
        data["nadal_exceeded"] = bool(c.nadal_exceeded)
        if args.y_other is not None:
            data["yq_other"] = float(c.yq_other)
            data["axle_sum"] = float(c.axle_sum)
            data["weinstock_exceeded"] = bool(c.weinstock_exceeded)
        exceeded = bool(c.nadal_exceeded) or bool(c.weinstock_exceeded)
        data["verdict"] = "limit exceeded" if exceeded else "below the limits"
    if args.json:
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        for k, v in data.items():
            print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
    return 1 if (exceeded and args.strict) else 0
