"""``wrprofile selftest en15302 DIR``: run the EN 15302:2008 conicity benchmark of a folder.

The benchmark data belongs to the user (digitised from the standard); the command only
reads it.  Exit status 0 when every case passes, 1 when one fails, 2 for a missing or
malformed folder.  The procedure is documented in :mod:`wrprofile.selftest`.
"""

from __future__ import annotations

import json

from wrprofile.cli import EXIT_FAIL, EXIT_OK


def register(sub) -> None:
    p = sub.add_parser(
        "selftest",
        help="benchmark self-tests (EN 15302:2008 equivalent conicity)",
        description="Run a published benchmark against this installation.",
    )
    tests = p.add_subparsers(dest="benchmark", metavar="BENCHMARK", parser_class=type(p))
    tests.required = True
    e = tests.add_parser(
        "en15302",
        help="EN 15302:2008 equivalent-conicity cases, from the tabulated Δr and end to end from the profiles",
        description="Every case of DIR/cases.csv, from the tabulated Δr (DIR/delta_r.csv, one row per point of "
                    "the case's declared grid) and end to end from DIR/profiles (wheel and rail origins at ±750 mm, "
                    "rails already inclined, no roll, r0 = D/2 per side, shifts over the grid ±1.5 mm), compared "
                    "with the reference band of DIR/conicity.csv. Amplitudes the Δr does not support are counted "
                    "(points_unsupported) and not checked. Exit 0 only if all pass, 1 if one fails, 2 for a "
                    "missing or malformed folder.",
    )
    e.add_argument("folder", metavar="DIR", help="benchmark folder laid out like ../shared/data/en15302_2008")
    e.add_argument("--json", action="store_true",
                   help='print {"passed": bool, "cases": [{"case", "route", "points_checked", "points_unsupported", '
                        '"points_outside_band", "points_in_supplementary_band", "max_abs_error", "passed"}, ...]}')
    e.set_defaults(func=run)


def run(args) -> int:
    from wrprofile.selftest import run_en15302

    result = run_en15302(args.folder)
    if args.json:
        print(json.dumps(result.as_dict()))
    else:
        print(result.format_table())
    return EXIT_OK if result.passed else EXIT_FAIL
