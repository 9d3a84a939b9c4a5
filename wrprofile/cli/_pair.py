"""The wheel/rail pair options shared by ``contact``, ``conicity``, ``hertz``, ``curving``.

Defaults are the nominal values of ``docs/methods.md`` §1.3 (``wrprofile.assembly.DEFAULTS``):
S1002 wheels on 60E1 rails at 1:40, gauge 1435 mm measured 14 mm below the top,
flange-back spacing 1360 mm, r0 = 460 mm, with wheelset roll.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from wrprofile.assembly import DEFAULTS, Inclination, Setup, decide_rail_position, parse_inclination, r0_from_header
from wrprofile.errors import SetupError

__all__ = ["add_pair_arguments", "setup_from_args", "shifts_from_args", "table_from_args", "parse_range",
           "load_pair_profile"]


def parse_range(text: str, name: str = "range", example: str = "-10:10:0.1") -> np.ndarray:
    """``"START:STOP:STEP"`` -> the values from START to STOP inclusive in steps of STEP.

    Raises ``SetupError`` for anything else (with the expected form).
    """
    parts = str(text).split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise SetupError(f"{name} {text!r} does not parse: use START:STOP:STEP, e.g. {example}") from None
    if not all(math.isfinite(v) for v in (start, stop, step)) or step <= 0 or stop < start:
        raise SetupError(f"{name} {text!r}: need STEP > 0 and STOP >= START")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 1_000_000:
        raise SetupError(f"{name} {text!r} asks for {n} values; at most 1,000,000")
    return np.round(start + step * np.arange(n), 10)


def add_pair_arguments(parser: argparse.ArgumentParser, *, shifts: bool = True) -> None:
    """Add the wheel/rail pair options to ``parser``."""
    g = parser.add_argument_group("wheel/rail pair (defaults: S1002 on 60E1 at 1:40, docs/methods.md §1.3)")
    g.add_argument("--wheel", metavar="W", help="wheel profile for both sides: file or standard name (default S1002)")
    g.add_argument("--wheel-left", metavar="W", help="left wheel profile (file measured as a left wheel, or name)")
    g.add_argument("--wheel-right", metavar="W", help="right wheel profile")
    g.add_argument("--rail", metavar="R", help="rail profile for both sides: file or standard name (default 60E1)")
    g.add_argument("--rail-left", metavar="R", help="left rail profile")
    g.add_argument("--rail-right", metavar="R", help="right rail profile")
    g.add_argument("--inclination", default=None,
                   help="rail inclination: 1:40 (default), 1:20, none, an angle such as 1.432deg or 0.025rad")
    g.add_argument("--rail-inclined", action="store_true",
                   help="the rail data is already in the inclined position: no rotation (default for a measured "
                        "rail: decided from the cant of its head, printed)")
    g.add_argument("--rail-upright", action="store_true",
                   help="the rail data is upright: apply the inclination (default for a measured rail: decided from "
                        "the cant of its head, printed)")
    g.add_argument("--smoothing", type=_smoothing_arg, metavar="LAM",
                   help="smoothing of measured profile files: 'auto' (default: at the estimated noise level), 'gcv', "
                        "or a smoothing-spline lam (0 interpolates); standard profiles are exact and not smoothed")
    g.add_argument("--gauge", type=float, default=DEFAULTS["gauge"], help="track gauge [mm] (default 1435)")
    g.add_argument("--gauge-depth", type=float, default=DEFAULTS["gauge_depth"],
                   help="gauge measuring depth below the rail top [mm] (default 14)")
    g.add_argument("--rail-origin-offset", type=float, metavar="MM",
                   help="put each rail profile's origin at this distance from the track centre [mm] instead of "
                        "placing the rails by gauge (EN 15302 benchmark: 750)")
    g.add_argument("--flange-back", type=float, default=DEFAULTS["flange_back"],
                   help="flange-back spacing [mm] (default 1360)")
    g.add_argument("--taping-offset", type=float, default=DEFAULTS["taping_offset"],
                   help="flange back to taping line (wheel profile origin) [mm] (default 70)")
    g.add_argument("--r0", type=float,
                   help="nominal rolling radius of both wheels [mm] (default: half the wheel diameter in a measured "
                        "wheel's header, else 460)")
    g.add_argument("--r0-left", type=float, help="nominal rolling radius of the left wheel [mm]")
    g.add_argument("--r0-right", type=float, help="nominal rolling radius of the right wheel [mm]")
    g.add_argument("--no-roll", action="store_true",
                   help="no wheelset roll: each wheel lowered onto its rail (EN 15302:2008 tables)")
    add_engine_argument(g)
    g.add_argument("--tolerance", type=float, default=0.01,
                   help="gap tolerance for multiple contact points [mm] (default 0.01)")
    if shifts:
        g.add_argument("--y", default="-10:10:0.1", metavar="START:STOP:STEP",
                       help="lateral shifts of the wheelset [mm] (default -10:10:0.1); write --y=-5:5:0.1")


def add_engine_argument(group, default: str = "numpy") -> None:
    """``--contact-engine``: numpy or the numba-compiled contact search (docs/contact.md, "Engines")."""
    from wrprofile._engine import ENGINES

    group.add_argument("--contact-engine", choices=ENGINES, default=None, metavar="{" + ",".join(ENGINES) + "}",
                       help=f"how the contact search runs: numpy, or compiled by numba (wrprofile[fast]; "
                            f"about 0.4-0.7 s to start, the contact search 3-6x faster); auto = numba where installed "
                            f"(default {default}, or WRPROFILE_CONTACT_ENGINE)")


def _smoothing_arg(text: str):
    """``--smoothing``: ``auto`` (None), ``gcv`` or a number >= 0."""
    from wrprofile.cli.profile import _smoothing

    return _smoothing(text)


def load_pair_profile(spec: str, kind: str, side: str, *, align: bool = True, smoothing=None):
    """A profile from a file path or a standard name (via ``wrprofile.load``: a standard name
    does not import the file readers).

    ``align=False`` keeps a file's own origin (rails placed by ``--rail-origin-offset``);
    ``smoothing`` applies to files only (a standard profile is exact and interpolated).
    """
    from pathlib import Path

    from wrprofile.loading import load as load_profile

    options = {}
    if not align:
        options["align"] = False
    if smoothing is not None and Path(str(spec)).is_file():
        options["smoothing"] = smoothing
    return load_profile(spec, kind=kind, side=side, **options)


def _print_profile_warnings(profiles, said: set | None = None) -> None:
    """Doubtful conventions found while reading (provenance steps 'warning: ...') go to stderr,
    once each (``said``: the lines already printed by this run, shared by its setups)."""
    seen = set() if said is None else said
    for p in profiles:
        for step in p.provenance.steps:
            if step.startswith("warning:") and (p.label, step) not in seen:
                seen.add((p.label, step))
                print(f"wrprofile: {p.label}: {step}", file=sys.stderr)


def _print_smoothing(profiles: dict, said: set | None = None) -> None:
    """One stderr line per measured profile file: how its curve was smoothed (strength,
    residual rms, estimated noise; ``Profile.smoothing_summary``); a file already reported
    in ``said`` (the lines printed by this run, shared by its setups) is not repeated."""
    seen = {}
    for slot, p in profiles.items():
        if p.analytic:
            continue
        kind, side = slot.split("_")[0], slot.split("_")[1]
        seen.setdefault((p.label, p.content_key), []).append((side, kind, p))
    for uses in seen.values():
        sides = [u[0] for u in uses]
        kind, p = uses[0][1], uses[0][2]
        who = f"{kind}s" if len(sides) == 2 else f"{sides[0]} {kind}"
        if said is not None:
            if (p.label, p.content_key) in said:
                continue
            said.add((p.label, p.content_key))
        print(f"wrprofile: {who} {p.label}: {p.smoothing_summary}", file=sys.stderr)


def setup_from_args(args, said: set | None = None) -> Setup:
    """The :class:`~wrprofile.assembly.Setup` described by the pair options.

    Decisions taken for the user are printed to stderr, one line each: how each measured
    profile was smoothed (strength, residual rms, estimated noise), whether each
    measured rail is upright or already inclined (:func:`wrprofile.assembly.decide_rail_position`,
    overridden by ``--rail-inclined`` / ``--rail-upright``), and a wheel's r0 taken from its
    file's header diameter (:func:`wrprofile.assembly.r0_from_header`, overridden by ``--r0``).
    ``said`` is a set shared by the setups of one run (``compare`` builds one per pair): a
    profile's smoothing line and reading warnings are then printed once, not once per pair.
    """
    wl = args.wheel_left or args.wheel or "S1002"
    wr = args.wheel_right or args.wheel or "S1002"
    rl = args.rail_left or args.rail or "60E1"
    rr = args.rail_right or args.rail or "60E1"
    inclination = inclination_from_args(args)
    smoothing = getattr(args, "smoothing", None)
    profiles = dict(
        wheel_left=load_pair_profile(wl, "wheel", "left", smoothing=smoothing),
        wheel_right=load_pair_profile(wr, "wheel", "right", smoothing=smoothing),
        # rails placed by their origins keep the files' own origins
        rail_left=load_pair_profile(rl, "rail", "left", align=args.rail_origin_offset is None, smoothing=smoothing),
        rail_right=load_pair_profile(rr, "rail", "right", align=args.rail_origin_offset is None, smoothing=smoothing),
    )
    _print_profile_warnings(profiles.values(), said)
    _print_smoothing(profiles, said)
    r0 = {}
    for side in ("left", "right"):
        given = getattr(args, f"r0_{side}")
        if given is None:
            given = args.r0
        if given is not None:
            r0[side] = given
            continue
        wheel = profiles[f"wheel_{side}"]
        from_header = r0_from_header(wheel)
        if from_header is not None:
            r0[side] = from_header
            print(f"wrprofile: {side} wheel {wheel.label}: r0 = {from_header:.4f} mm from the header wheel diameter "
                  f"{wheel.provenance.fact('wheel_diameter_mm')} mm (give --r0 to override)", file=sys.stderr)
        else:
            r0[side] = DEFAULTS["r0"]
    position = rail_position_from_args(args)
    inclined = {}
    said = set()
    ambiguous = []  # (who, sides, decision): said once the setup exists, with both readings' tan γe
    for side in ("left", "right"):
        rail = profiles[f"rail_{side}"]
        decision = decide_rail_position(rail, inclination, position)
        inclined[side] = decision.inclined
        if decision.text in said:  # the same rail file on both sides: said once
            ambiguous = [(w, s + (side,), d) if d.text == decision.text else (w, s, d) for w, s, d in ambiguous]
            continue
        said.add(decision.text)
        both = "rails" if rr == rl else f"{side} rail"
        if decision.warning and math.isfinite(decision.cant_deg):
            ambiguous.append((both, (side,), decision))
        elif decision.warning:
            print(f"wrprofile: warning: {both}: {decision.warning}", file=sys.stderr)
        elif not rail.analytic and position == "auto" and not inclination.already_inclined:
            print(f"wrprofile: {both}: {decision.text}", file=sys.stderr)
    setup = Setup(
        **profiles,
        gauge=args.gauge,
        gauge_depth=args.gauge_depth,
        inclination=inclination,
        flange_back=args.flange_back,
        taping_offset=args.taping_offset,
        r0_left=r0["left"],
        r0_right=r0["right"],
        rail_origin_offset=args.rail_origin_offset,
        rail_left_inclined=inclined["left"],
        rail_right_inclined=inclined["right"],
    )
    for who, sides, decision in ambiguous:
        print(f"wrprofile: warning: {who}: {_with_both_conicities(decision.warning, setup, sides, args)}",
              file=sys.stderr)
    return setup


def _with_both_conicities(warning: str, setup: Setup, sides, args) -> str:
    """The ambiguous-cant warning with tan γe at the reference amplitude under both readings of
    the rails ``sides`` (already inclined / upright; EN 15302 via ``wrprofile.conicity.conicity_of``)."""
    from wrprofile.conicity import conicity_of
    from wrprofile.errors import WrProfileError

    values = {}
    try:
        for reading in (True, False):
            variant = setup.replace(**{f"rail_{s}_inclined": reading for s in sides})
            res = conicity_of(variant, roll=not getattr(args, "no_roll", False))
            values[reading] = (float(res.tan_gamma_e_reference), float(res.reference_amplitude))
        amp = values[True][1]
        same = abs(values[False][1] - amp) < 1e-9
        effect = (f"tan γe at the reference amplitude {amp:g} mm: {values[True][0]:.3f} if already inclined, "
                  f"{values[False][0]:.3f} if upright" + ("" if same else f" (reference amplitude {values[False][1]:g} mm)"))
    except WrProfileError as exc:
        effect = f"tan γe under both readings not computed ({str(exc).splitlines()[0]})"
    key = "; give --rail-inclined or --rail-upright"
    return warning.replace(key, f"; {effect}{key}") if key in warning else f"{warning}; {effect}"


def rail_position_from_args(args) -> str:
    """``"inclined"`` (``--rail-inclined``), ``"upright"`` (``--rail-upright``) or ``"auto"``; both is an error."""
    upright = getattr(args, "rail_upright", False)
    if args.rail_inclined and upright:
        raise SetupError("--rail-inclined (rail data already inclined) contradicts --rail-upright: give one of them")
    return "inclined" if args.rail_inclined else ("upright" if upright else "auto")


def inclination_from_args(args) -> Inclination:
    """``--inclination`` (default 1:40) or ``--rail-inclined``; both together are a contradiction."""
    if args.rail_inclined:
        if args.inclination not in (None, "inclined"):
            raise SetupError(f"--rail-inclined (rail data already inclined, no rotation) contradicts --inclination "
                             f"{args.inclination}: give one of them")
        return Inclination(0.0, already_inclined=True, label="inclined")
    return parse_inclination(args.inclination if args.inclination is not None else "1:40")


def shifts_from_args(args) -> np.ndarray:
    """The lateral shifts of ``--y`` [mm]."""
    return parse_range(args.y, "--y")


def table_from_args(args, y=None):
    """The contact table of the pair options (shifts from ``--y`` unless ``y`` is given)."""
    from wrprofile.contact import contact_table

    setup = setup_from_args(args)
    shifts = shifts_from_args(args) if y is None else y
    return contact_table(setup, shifts, roll=not args.no_roll, tolerance=args.tolerance)
