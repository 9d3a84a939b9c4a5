"""``wrprofile klingel``: Klingel wavelength and frequency of the kinematic oscillation (``docs/methods.md`` §3.1, §3.6).

* With ``--conicity`` (one value or several, optionally with ``--amplitude-mm`` per value):
  ``L = 2π √(e0 r0 / λ)``, ``f = v / L``; ``--r0`` and ``--e0-mm`` in mm.
* Without it: the wheel/rail pair options (default S1002 on 60E1 at 1:40); the
  equivalent conicity ``tan γe(ŷ)`` of the pair (EN 15302 reference method,
  ``wrprofile.conicity``) at the amplitudes of ``--amplitude-mm`` (default 3 mm) gives
  ``L(ŷ)`` and ``f(ŷ)``.

Output in m and Hz (``wavelength_m``, ``frequency_hz``).
"""

from __future__ import annotations

import json
import math

from wrprofile.errors import ConicityError, SetupError


def register(sub) -> None:
    from wrprofile.cli._pair import add_pair_arguments

    p = sub.add_parser(
        "klingel",
        help="Klingel wavelength and frequency from a conicity or from the conicity function of a pair",
        description="Klingel (docs/methods.md §3.1/3.6): L = 2π sqrt(e0 r0 / conicity), f = v / L. With --conicity "
                    "(r0, e0 in mm), or from the equivalent conicity of the wheel/rail pair at --amplitude-mm. "
                    "Output in m and Hz.",
    )
    p.add_argument("--conicity", type=float, nargs="+", help="conicity λ or tan γe value(s) [-]")
    p.add_argument("--amplitude-mm", dest="amplitude", type=float, nargs="+", metavar="MM",
                   help="amplitude(s) ŷ [mm]: one per --conicity value, or where to evaluate the pair's "
                        "conicity function (default 3)")
    p.add_argument("--e0-mm", dest="e0", type=float,
                   help="half distance between the nominal contact points [mm] (default 750; with the pair options "
                        "it follows from --flange-back and --taping-offset)")
    p.add_argument("--speed-kmh", type=float, metavar="KMH", help="running speed [km/h]")
    p.add_argument("--speed-ms", type=float, metavar="M/S", help="running speed [m/s]")
    add_pair_arguments(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    from wrprofile.cli._output import add_renamed

    add_renamed(p, "--amplitude", "--amplitude-mm", "[mm]")
    add_renamed(p, "--e0", "--e0-mm", "[mm]")
    p.set_defaults(func=run)


def _speed(args) -> float | None:
    from wrprofile.curving import MM_PER_S_PER_KMH

    if args.speed_kmh is not None and args.speed_ms is not None:
        raise SetupError("give the speed once: --speed-kmh or --speed-ms")
    v = None
    if args.speed_kmh is not None:
        v = args.speed_kmh * MM_PER_S_PER_KMH
    elif args.speed_ms is not None:
        v = args.speed_ms * 1000.0
    if v is not None and not (math.isfinite(v) and v >= 0):
        raise SetupError(f"speed {v / 1000:g} m/s: it must be a finite number ≥ 0")
    return v


def _none(v):
    v = float(v)
    return v if math.isfinite(v) else None


def run(args) -> int:
    import numpy as np

    from wrprofile.curving import klingel

    speed = _speed(args)
    if args.conicity is not None:
        from wrprofile.cli.conicity import changed_pair_options

        clash = changed_pair_options(args, allowed=("r0",))
        if clash:
            raise SetupError(f"--conicity gives the conicity directly; {', '.join(clash)} cannot be used with it: use "
                             "either --conicity (with --r0, --e0-mm) or the pair options")
        lam = np.asarray(args.conicity, dtype=float)
        bad = ~(np.isfinite(lam) & (lam > 0))
        if bad.any():
            raise ConicityError(f"--conicity {lam[bad][0]:g}: it must be positive (no kinematic oscillation otherwise)")
        amp = None
        if args.amplitude is not None:
            if len(args.amplitude) != lam.size:
                raise ConicityError(f"{len(args.amplitude)} --amplitude-mm value(s) for {lam.size} --conicity value(s): "
                                    "give one amplitude per conicity value, or none")
            amp = np.asarray(args.amplitude, dtype=float)
        r0 = args.r0 if args.r0 is not None else 460.0
        e0 = args.e0 if args.e0 is not None else 750.0
        res = klingel(lam, r0, e0, speed_mm_s=speed, amplitude_mm=amp)
        source = "given conicity"
    else:
        if args.e0 is not None:
            raise SetupError("--e0-mm applies with --conicity only; with the pair options e0 follows from "
                             "--flange-back and --taping-offset")
        from wrprofile.cli._pair import table_from_args
        from wrprofile.conicity import conicity_function

        table = table_from_args(args)
        setup = table.setup
        r0 = 0.5 * (setup.r0_left + setup.r0_right)
        e0 = float(setup.e0)
        amp = np.asarray(args.amplitude if args.amplitude is not None else [3.0], dtype=float)
        cf = conicity_function(table.delta_r_function(), amp, r0_mm=r0, e0_mm=e0)
        res = klingel(cf.tan_gamma_e, r0, e0, speed_mm_s=speed, amplitude_mm=amp)
        source = f"equivalent conicity of the pair ({cf.method} method, EN 15302)"
    n = res.wavelength.size
    single = n == 1

    def pack(values):
        vals = [_none(v) for v in np.atleast_1d(values)]
        return vals[0] if single else vals

    data = {
        "source": source, "r0_mm": float(r0), "e0_mm": float(e0),
        "conicity": pack(res.conicity),
    }
    if res.amplitude is not None:
        data["amplitude_mm"] = pack(res.amplitude)
    data["wavelength_m"] = pack(res.wavelength / 1000.0)
    if speed is not None:
        data["speed_kmh"] = speed / (1e6 / 3600.0)
        data["frequency_hz"] = pack(res.frequency)
    if args.json:
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        for k, v in data.items():
            print(f"{k}: {v:.6g}" if isinstance(v, float) else f"{k}: {v}")
    return 0
