"""The whole analysis of one wheel/rail pair, and the conicity map over gauge × flange-back.

Numeric core: it only puts the existing procedure steps together, one function each,

1. :func:`pair_conicity` — the conicity function of a contact table with the reference
   amplitude of the EN 14363 / TSI rule from the lateral play ``TG − SR`` of the setup
   (:func:`wrprofile.assembly.lateral_play`, :func:`wrprofile.conicity.reference_amplitude`);
   ``wrprofile conicity`` and ``wrprofile analyse`` both use it, so they print the same values;
2. :func:`analyse_pair` — contact table → Δr, conicity by the EN 15302 reference method and
   by the other methods (:data:`wrprofile.conicity.METHODS`), radial steering of both outer
   rails (:func:`wrprofile.curving.curving_from_table`), Hertz contact along the table
   (:func:`wrprofile.hertz.hertz_along_table`);
3. :func:`conicity_map` — tan γe at the reference amplitude over a grid of track gauges and
   flange-back spacings: the same profiles, the assembly dimensions varied (the
   sensitivity study otherwise scripted by hand).

Units: mm, N, MPa, rad as everywhere (``docs/conventions.md``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from wrprofile.assembly import Setup, lateral_play
from wrprofile._display import Display
from wrprofile.conicity import METHODS, ConicityResult, setup_lateral_play
from wrprofile.contact import DEFAULT_TOLERANCE, ContactTable, contact_table
from wrprofile.errors import WrProfileError
from wrprofile._units import renamed

__all__ = [
    "DEFAULT_WHEEL_LOAD",
    "DEFAULT_CURVE_RADIUS",
    "SUMMARY_AMPLITUDES",
    "pair_conicity",
    "PairAnalysis",
    "analyse_pair",
    "ConicityMap",
    "conicity_map",
    "DEFAULT_MAP_GAUGES",
    "DEFAULT_MAP_FLANGE_BACKS",
    "MAP_SHIFTS",
]

#: Vertical wheel load of the Hertz summary [N]: 100 kN, a round reference value (a 20.4 t
#: axle); a named choice, not a standard's value (``wrprofile analyse --wheel-load``).
DEFAULT_WHEEL_LOAD = 100_000.0
#: Reference curve of the rolling-radii coefficient candidate [mm] (500 m, as ``wrprofile conicity``).
DEFAULT_CURVE_RADIUS = 500_000.0
#: Amplitudes of the printed summary [mm].
SUMMARY_AMPLITUDES = (1.0, 2.0, 3.0, 4.0)
#: Default grid of the conicity map: gauges 1430 … 1440 mm in 2.5 mm steps [mm].
DEFAULT_MAP_GAUGES = np.round(np.arange(1430.0, 1440.0 + 1e-9, 2.5), 10)
#: ... and flange-back spacings 1357 … 1363 mm in 1.5 mm steps (EN 13715 / UIC 510-2: 1360 ± 3) [mm].
DEFAULT_MAP_FLANGE_BACKS = np.round(np.arange(1357.0, 1363.0 + 1e-9, 1.5), 10)
#: Lateral shifts of each map cell [mm]: ±8 mm at 0.1 mm carries every reference amplitude (≤ 3 mm).
MAP_SHIFTS = np.round(np.arange(-80, 81) * 0.1, 10)


@renamed(amplitudes="amplitudes_mm [mm]", tg_minus_sr="tg_minus_sr_mm [mm]",
         regression_step="regression_step_mm [mm]", e0="e0_mm [mm]")
def pair_conicity(table: ContactTable, amplitudes_mm=None, *, method: str = "reference",
                  tg_minus_sr_mm: float | None = None, reference_amplitude_mm: float | None = None,
                  regression_step_mm: float | None = None, e0_mm: float | None = None) -> tuple[ConicityResult, list]:
    """Conicity function of a contact table with the reference amplitude from the setup's play
    (:func:`wrprofile.conicity.conicity_of`), and the notes as a list.

    The lateral play ``TG − SR`` [mm] is measured on the setup
    (:func:`wrprofile.assembly.lateral_play`) unless ``tg_minus_sr_mm`` or
    ``reference_amplitude_mm`` is given; it sets the reference amplitude by the EN 14363 /
    TSI rule (:func:`wrprofile.conicity.reference_amplitude`).  Where it cannot be measured
    (a rail without a gauge point) 3 mm is assumed and a note says so.

    Parameters
    ----------
    table : ContactTable
        With its setup (``r0``, ``e0`` and the play come from it).
    amplitudes_mm : array_like, optional
        [mm]; default :func:`wrprofile.conicity.default_amplitudes`.
    method, regression_step_mm
        As for :func:`wrprofile.conicity.conicity_function`.
    tg_minus_sr_mm, reference_amplitude_mm : float, optional
        [mm]
    e0_mm : float, optional
        Half distance of the contact points for Klingel [mm] (default the setup's).

    Returns
    -------
    (ConicityResult, list of str)
        The result and the notes (e.g. the play could not be measured).
    """
    from wrprofile.conicity import conicity_of, setup_lateral_play

    notes = []
    if tg_minus_sr_mm is None and reference_amplitude_mm is None and table.setup is not None:
        _, note = setup_lateral_play(table.setup)
        if note:
            notes.append(note)
    res = conicity_of(table, amplitudes_mm, method=method, tg_minus_sr_mm=tg_minus_sr_mm,
                      reference_amplitude_mm=reference_amplitude_mm, regression_step_mm=regression_step_mm, e0_mm=e0_mm)
    return res, notes


def _value_at(res: ConicityResult, amplitude: float) -> float:
    """tan γe of ``res`` at one of its amplitudes [-] (NaN if it is not one of them)."""
    hit = np.flatnonzero(np.isclose(res.amplitude, amplitude, atol=1e-9))
    return float(res.tan_gamma_e[hit[0]]) if hit.size else math.nan


@dataclass(frozen=True, eq=False)
class PairAnalysis(Display):
    """Everything ``wrprofile analyse`` reports for one wheel/rail pair.

    Attributes
    ----------
    table : ContactTable
        Contact per lateral shift (with its setup).
    conicity : ConicityResult
        EN 15302 reference method, reference amplitude from ``TG − SR``.
    methods : dict of str -> ConicityResult
        The other methods of :data:`wrprofile.conicity.METHODS` on the same Δr.
    curving : dict of str -> CurvingResult
        Radial steering with the ``"right"`` and the ``"left"`` rail outside, for
        ``curve_radius``.
    hertz : HertzTableResult
        Hertz contact at every shift for ``wheel_load``.
    wheel_load : float
        [N]
    curve_radius : float
        [mm]
    lateral_play : float
        ``TG − SR`` [mm] (NaN where it could not be measured).
    notes, unconfirmed : tuple of str
        Notes and the unconfirmed choices the numbers depend on.
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    table: ContactTable
    conicity: ConicityResult
    methods: dict
    curving: dict
    hertz: object
    wheel_load: float
    curve_radius: float
    lateral_play: float
    notes: tuple = ()
    unconfirmed: tuple = ()
    warnings: tuple = field(default=())

    @property
    def setup(self) -> Setup:
        return self.table.setup

    def centre_index(self) -> int:
        """Index of the shift closest to the centred wheelset (y = 0)."""
        return int(np.argmin(np.abs(self.table.y)))

    def as_dict(self) -> dict:
        """Plain values (JSON-safe: None for NaN) of the printed summary (``summary()`` gives
        the lines, ``to_dataframe()`` the scalars as one row)."""
        res = self.conicity
        t = self.table
        i0 = self.centre_index()
        pmax = [self.hertz.point(s).max_pressure[i0] for s in ("left", "right")]
        out = {
            "setup": self.setup.describe(),
            "roll": "solved" if t.roll_used else "none",
            "y_range_mm": [float(t.y[0]), float(t.y[-1])],
            "n_shifts": int(t.y.size),
            "method": res.method,
            "conicity_at_mm": {f"{a:g}": _num(_value_at(res, a)) for a in SUMMARY_AMPLITUDES},
            "reference_amplitude_mm": res.reference_amplitude,
            "reference_amplitude_basis": res.reference_amplitude_basis,
            "tan_gamma_e_at_reference": _num(res.tan_gamma_e_reference),
            "lateral_play_mm": _num(self.lateral_play),
            "nonlinearity_per_mm": {k: _num(v) for k, v in res.nonlinearity.items()},
            "other_methods_at_reference": {m: _num(r.tan_gamma_e_reference) for m, r in self.methods.items()},
            "jumps": [{"y_mm": j.y, "side": j.side, "wheel_y_before_mm": j.wheel_y_before,
                       "wheel_y_after_mm": j.wheel_y_after, "delta_r_before_mm": j.delta_r_before,
                       "delta_r_after_mm": j.delta_r_after} for j in t.jumps],
            "max_contacts": int(max(t.n_contacts_left.max(), t.n_contacts_right.max())),
            "curve_radius_m": self.curve_radius / 1000.0,
            "curving": {
                f"{side}_outer": {
                    "flange_contact_y_mm": _num(c.flange_contact_y),
                    "delta_r_before_flange_mm": _num(c.delta_r_before_flange),
                    "min_radius_pure_rolling_m": _num(c.min_radius_pure_rolling / 1000.0),
                } for side, c in self.curving.items()
            },
            "wheel_load_n": self.wheel_load,
            "hertz_centred": {
                "y_mm": float(t.y[i0]),
                "p_max_left_mpa": _num(pmax[0]),
                "p_max_right_mpa": _num(pmax[1]),
                "a_right_mm": _num(self.hertz.right.a[i0]),
                "b_right_mm": _num(self.hertz.right.b[i0]),
                "flag_right": str(np.asarray(self.hertz.right.reason, dtype=object).ravel()[i0]),
            },
            "notes": list(self.notes),
            "unconfirmed": list(self.unconfirmed),
            "warnings": list(self.warnings),
        }
        return out


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


@renamed(wheel_load="wheel_load_n [N]", curve_radius="curve_radius_mm [mm] (500 m = 500000)",
         tg_minus_sr="tg_minus_sr_mm [mm]")
def analyse_pair(table: ContactTable, *, wheel_load_n: float = DEFAULT_WHEEL_LOAD,
                 curve_radius_mm: float = DEFAULT_CURVE_RADIUS, tg_minus_sr_mm: float | None = None,
                 reference_amplitude_mm: float | None = None) -> PairAnalysis:
    """All the values of one pair from its contact table (see the module docstring).

    Parameters
    ----------
    table : ContactTable
        Contact per shift, with its setup (``contact_table(setup, y)``).
    wheel_load_n : float
        Vertical wheel load ``Q`` for Hertz [N] (default :data:`DEFAULT_WHEEL_LOAD`).
    curve_radius_mm : float
        Reference curve for the radial-steering values [mm] (default 500 m).
    tg_minus_sr_mm, reference_amplitude_mm : float, optional
        Override the reference amplitude rule's input (:func:`pair_conicity`) [mm].

    Returns
    -------
    PairAnalysis
        Warnings raised by the steps (validity of Hertz, unsupported amplitudes, the
        unconfirmed regression weighting) are collected in ``warnings``, not emitted.
    """
    from wrprofile.curving import curving_from_table
    from wrprofile.hertz import hertz_along_table

    caught = []
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res, notes = pair_conicity(table, tg_minus_sr_mm=tg_minus_sr_mm, reference_amplitude_mm=reference_amplitude_mm)
        others = {}
        for m in METHODS:
            if m == "reference":
                continue
            others[m], _ = pair_conicity(table, method=m, tg_minus_sr_mm=tg_minus_sr_mm,
                                         reference_amplitude_mm=reference_amplitude_mm)
        curving = {side: curving_from_table(table, curve_radius_mm, outer_rail=side) for side in ("right", "left")}
        hertz = hertz_along_table(table, wheel_load_n)
    for w in rec:
        msg = str(w.message)
        if msg not in caught:
            caught.append(msg)
    try:
        play = lateral_play(table.setup) if tg_minus_sr_mm is None else float(tg_minus_sr_mm)
    except WrProfileError:
        play = math.nan
    unconfirmed = list(res.unconfirmed)
    for r in others.values():
        unconfirmed += [u for u in r.unconfirmed if u not in unconfirmed]
    return PairAnalysis(table=table, conicity=res, methods=others, curving=curving, hertz=hertz,
                        wheel_load=float(wheel_load_n), curve_radius=float(curve_radius_mm), lateral_play=play,
                        notes=tuple(notes), unconfirmed=tuple(unconfirmed), warnings=tuple(caught))


@dataclass(frozen=True, eq=False)
class ConicityMap(Display):
    """tan γe at the reference amplitude over track gauge × flange-back spacing.

    Attributes
    ----------
    gauge : ndarray (n_g,)
        Track gauges [mm].
    flange_back : ndarray (n_b,)
        Flange-back spacings [mm].
    tan_gamma_e : ndarray (n_b, n_g)
        Conicity at the reference amplitude of each cell [-]; NaN where the wheelset does
        not fit or the contact failed (``errors`` says why).
    reference_amplitude : ndarray (n_b, n_g)
        The amplitude used in each cell [mm] (from that cell's ``TG − SR``).
    lateral_play : ndarray (n_b, n_g)
        ``TG − SR`` of each cell [mm]; NaN where it cannot be measured (a rail without a
        gauge point, a wheel without a flange: the reference amplitude is then 3 mm,
        :func:`wrprofile.conicity.setup_lateral_play`).
    errors : tuple of str
        One line per failed cell.
    base : dict
        The setup the cells vary (``Setup.describe()``).
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    gauge: np.ndarray
    flange_back: np.ndarray
    tan_gamma_e: np.ndarray
    reference_amplitude: np.ndarray
    lateral_play: np.ndarray
    errors: tuple = ()
    base: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("gauge", "flange_back", "tan_gamma_e", "reference_amplitude", "lateral_play"):
            a = np.array(getattr(self, name), dtype=float, copy=True)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def to_dataframe(self):
        """One row per cell: ``gauge_mm``, ``flange_back_mm``, ``lateral_play_mm``,
        ``reference_amplitude_mm``, ``tan_gamma_e`` (pandas imported here, at the edge)."""
        import pandas as pd

        G, B = np.meshgrid(self.gauge, self.flange_back)
        return pd.DataFrame({"gauge_mm": G.ravel(), "flange_back_mm": B.ravel(),
                             "lateral_play_mm": self.lateral_play.ravel(),
                             "reference_amplitude_mm": self.reference_amplitude.ravel(),
                             "tan_gamma_e": self.tan_gamma_e.ravel()})


def conicity_map(setup: Setup, gauges=None, flange_backs=None, *, y=None, roll: bool = True,
                 tolerance: float = DEFAULT_TOLERANCE, progress=None) -> ConicityMap:
    """Conicity at the reference amplitude for every gauge × flange-back spacing.

    Each cell is the setup with ``gauge`` and ``flange_back`` replaced, its own contact
    table over ``y`` and its own reference amplitude from its ``TG − SR``
    (:func:`pair_conicity`).  A cell where the wheelset does not fit the track
    (``SR ≥ TG``) or the contact fails is NaN and listed in ``errors``.

    Parameters
    ----------
    setup : Setup
        The pair and the other dimensions.
    gauges, flange_backs : array_like, optional
        [mm]; defaults :data:`DEFAULT_MAP_GAUGES`, :data:`DEFAULT_MAP_FLANGE_BACKS`.
    y : array_like, optional
        Lateral shifts of each cell [mm] (default :data:`MAP_SHIFTS`, ±8 mm).
    roll, tolerance
        As for :func:`wrprofile.contact.contact_table`.
    progress : callable, optional
        Called with no argument after each cell (a progress bar's ``update``).

    Returns
    -------
    ConicityMap
    """
    g = np.atleast_1d(np.asarray(DEFAULT_MAP_GAUGES if gauges is None else gauges, dtype=float))
    b = np.atleast_1d(np.asarray(DEFAULT_MAP_FLANGE_BACKS if flange_backs is None else flange_backs, dtype=float))
    y = MAP_SHIFTS if y is None else np.asarray(y, dtype=float)
    tg = np.full((b.size, g.size), np.nan)
    ref = np.full_like(tg, np.nan)
    play = np.full_like(tg, np.nan)
    errors = []
    for i, fb in enumerate(b):
        for j, gg in enumerate(g):
            try:
                s = setup.replace(gauge=float(gg), flange_back=float(fb))
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t = contact_table(s, y, roll=roll, tolerance=tolerance)
                    res, _ = pair_conicity(t, amplitudes_mm=[1.0])
                tg[i, j] = res.tan_gamma_e_reference
                ref[i, j] = res.reference_amplitude
                known, _ = setup_lateral_play(s)  # None: no gauge point or no flange (the rule assumed 3 mm)
                play[i, j] = np.nan if known is None else known
            except WrProfileError as exc:
                errors.append(f"gauge {gg:g} mm, flange-back {fb:g} mm: {exc}")
            if progress is not None:
                progress()
    return ConicityMap(gauge=g, flange_back=b, tan_gamma_e=tg, reference_amplitude=ref, lateral_play=play,
                       errors=tuple(errors), base=setup.describe())
