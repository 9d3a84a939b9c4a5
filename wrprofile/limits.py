"""Maintenance limits of the wheel measures and plausibility flags (a flag, never an error).

Two things live here:

* **Limit sets** (:class:`LimitSet`): lower/upper bounds of the flange measures Sh, Sd, qR,
  by wheel diameter where the source makes them depend on it.  :data:`EN15313` holds the
  in-service limits of EN 15313:2016 (*Railway applications - In-service wheelset operation
  requirements*), clause 6.2 "Wheelset dimensional limits", geometry of the wheel tread
  (its figure and table of Sd, Sh and qR by diameter band); the same numbers are the
  in-service limits of the TSI LOC&PAS, Commission Regulation (EU) No 1302/2014, 4.2.3.5.2.2,
  Table 5.  The published text was not at hand when this was written, so every value carries
  ``confirmed=False`` and the output says "unconfirmed" beside it; check them against your
  copy of the standard (or pass your own set: :func:`read_limits`).
* **Plausibility flags** (:func:`plausibility_flags`): measures outside those limits,
  equivalent conicity above 1 (no real wheelset runs there; EN 14363 / EN 15302 values are
  0.05-0.6) and flange contact that starts within ±1 mm of the centred position (a
  wheelset that cannot run on its treads).  These mark results a person should look at;
  the numbers are still reported.

Numeric core: no pandas, no files except the small CSV or YAML of :func:`read_limits` (stdlib ``csv``;
PyYAML for YAML, an optional dependency).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from wrprofile.errors import SetupError

__all__ = ["Limit", "LimitSet", "LimitCheck", "EN15313", "LIMIT_SETS", "limit_set", "read_limits",
           "check_measures", "plausibility_flags", "YAML_SUFFIXES", "CONICITY_PLAUSIBLE_MAX", "FLANGE_CONTACT_PLAUSIBLE_MIN",
           "MEASURES"]

#: The wheel measures a limit may bound (keys of :func:`check_measures`' ``values``).
MEASURES = ("Sh", "Sd", "qR")
#: Equivalent conicity above this is implausible for a running wheelset [-].
CONICITY_PLAUSIBLE_MAX = 1.0
#: Flange contact starting within this lateral shift of the centre is implausible [mm].
FLANGE_CONTACT_PLAUSIBLE_MIN = 1.0


@dataclass(frozen=True)
class Limit:
    """Bounds of one measure in one wheel-diameter band.

    Attributes
    ----------
    measure : {"Sh", "Sd", "qR"}
    lower, upper : float or None
        Admissible range [mm], inclusive; None where unbounded.
    d_min, d_max : float
        Wheel diameters the limit applies to, ``d_min <= D < d_max`` [mm].
    clause : str
        Where the value comes from.
    confirmed : bool
        False when the value could not be checked against the published text.
    """

    measure: str
    lower: float | None
    upper: float | None
    d_min: float = 0.0
    d_max: float = math.inf
    clause: str = ""
    confirmed: bool = True

    def __post_init__(self):
        if self.measure not in MEASURES:
            raise SetupError(f"limit for unknown measure {self.measure!r}; known: {', '.join(MEASURES)}")
        for name in ("lower", "upper"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise SetupError(f"limit {self.measure}: {name} must be a finite number [mm] or empty, got {v!r}")
        if self.lower is None and self.upper is None:
            raise SetupError(f"limit {self.measure}: give a lower or an upper bound")
        if self.lower is not None and self.upper is not None and self.lower > self.upper:
            raise SetupError(f"limit {self.measure}: lower {self.lower} > upper {self.upper}")
        if not (self.d_min >= 0 and self.d_max > self.d_min):
            raise SetupError(f"limit {self.measure}: diameter band {self.d_min}-{self.d_max} mm is empty")

    def applies(self, diameter: float) -> bool:
        """True when the wheel diameter [mm] falls in this band."""
        return self.d_min <= diameter < self.d_max

    def text(self) -> str:
        """``27.5 <= Sh <= 36 mm`` style description."""
        lo = "" if self.lower is None else f"{self.lower:g} <= "
        hi = "" if self.upper is None else f" <= {self.upper:g}"
        return f"{lo}{self.measure}{hi} mm"


@dataclass(frozen=True)
class LimitCheck:
    """Result of checking one measure: ``ok`` is None when the value or a limit is missing."""

    measure: str
    value: float | None
    limit: Limit | None
    ok: bool | None

    def message(self) -> str:
        """One phrase for flags and summaries (names the limit and its source)."""
        if self.limit is None or self.value is None or self.ok is None or self.ok:
            return ""
        note = "" if self.limit.confirmed else ", value unconfirmed"
        return f"{self.measure} {self.value:.2f} mm outside {self.limit.text()} ({self.limit.clause}{note})"


@dataclass(frozen=True)
class LimitSet:
    """A named collection of :class:`Limit` (at most one per measure and diameter)."""

    name: str
    limits: tuple[Limit, ...]

    def for_diameter(self, measure: str, diameter: float) -> Limit | None:
        """The limit of ``measure`` for a wheel of ``diameter`` [mm], or None."""
        for lim in self.limits:
            if lim.measure == measure and lim.applies(diameter):
                return lim
        return None


_EN = "EN 15313:2016 6.2 (TSI LOC&PAS 4.2.3.5.2.2 Table 5)"

#: In-service limits of the flange measures by wheel diameter (module docstring; all unconfirmed).
EN15313 = LimitSet("EN15313", (
    # flange thickness Sd [mm]
    Limit("Sd", 22.0, 33.0, 840.0, math.inf, _EN, False),
    Limit("Sd", 25.0, 33.0, 760.0, 840.0, _EN, False),
    Limit("Sd", 27.5, 33.0, 330.0, 760.0, _EN, False),
    # flange height Sh [mm]
    Limit("Sh", 27.5, 36.0, 760.0, math.inf, _EN, False),
    Limit("Sh", 29.5, 36.0, 630.0, 760.0, _EN, False),
    Limit("Sh", 31.5, 36.0, 330.0, 630.0, _EN, False),
    # flange slope qR [mm]
    Limit("qR", 6.5, None, 330.0, math.inf, _EN, False),
))

#: Limit sets known by name (``--limits EN15313``).
LIMIT_SETS = {"EN15313": EN15313}


#: File name endings read as YAML by :func:`limit_set` (anything else is read as CSV).
YAML_SUFFIXES = (".yaml", ".yml")


def limit_set(spec) -> LimitSet:
    """A :class:`LimitSet` by name (:data:`LIMIT_SETS`) or from a CSV or YAML file (:func:`read_limits`)."""
    if isinstance(spec, LimitSet):
        return spec
    key = str(spec).strip()
    for name, ls in LIMIT_SETS.items():
        if key.upper().replace(" ", "") == name:
            return ls
    p = Path(key)
    if p.is_file():
        return read_limits(p)
    raise SetupError(f"limits {spec!r}: neither a known set ({', '.join(LIMIT_SETS)}) nor a CSV or YAML file; a "
                     "CSV has the columns measure,lower,upper[,d_min,d_max,clause], a YAML file a list 'limits:' "
                     "of entries with those keys")


def read_limits(path) -> LimitSet:
    """A user limit set from CSV or YAML [mm].

    CSV: columns ``measure,lower,upper`` and optionally ``d_min,d_max,clause``; lines
    starting with ``#`` are comments.  YAML (``.yaml``/``.yml``, read with PyYAML's
    ``safe_load``): a mapping with an optional ``name`` and a list ``limits`` of entries with
    the same keys, or that list alone::

        name: house rules
        limits:
          - {measure: Sd, lower: 22, upper: 33, d_min: 840, clause: house rule 4.1}
          - {measure: qR, lower: 6.5}

    An empty or missing ``lower``/``upper`` means unbounded; ``d_min``/``d_max`` default to all
    diameters.  Values are taken as confirmed (they are yours).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise SetupError(f"{p}: a limits file must be UTF-8 text (CSV: measure,lower,upper,...; or YAML)") from None
    if p.suffix.lower() in YAML_SUFFIXES:
        name, rows = _yaml_rows(p, text)
    else:
        name, rows = p.stem, _csv_rows(p, text)
    out = [_limit_from_row(p, i, r) for i, r in enumerate(rows, start=1)]
    if not out:
        raise SetupError(f"{p}: no limits in the file")
    return LimitSet(name, tuple(out))


def _csv_rows(p: Path, text: str) -> list[dict]:
    """The data rows of a limits CSV as ``{column: text}`` (stdlib ``csv``)."""
    rows = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.DictReader(rows)
    need = {"measure", "lower", "upper"}
    if reader.fieldnames is None or not need <= {f.strip() for f in reader.fieldnames}:
        raise SetupError(f"{p}: a limits CSV needs the header columns measure,lower,upper (optional d_min,d_max,"
                         f"clause); got {reader.fieldnames}")
    return [{(k or "").strip(): (v or "").strip() for k, v in raw.items()} for raw in reader]


def _yaml_rows(p: Path, text: str) -> tuple[str, list[dict]]:
    """The name and the entries of a limits YAML file."""
    try:
        import yaml
    except ImportError:
        raise SetupError(f"{p}: reading limits from YAML needs PyYAML: pip install 'wrprofile[yaml]' (or pyyaml), "
                         "or give the limits as CSV (measure,lower,upper,d_min,d_max,clause)") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" at line {where.line + 1}" if where is not None else ""
        raise SetupError(f"{p}: not valid YAML{at} ({getattr(exc, 'problem', None) or exc})") from None
    name = p.stem
    if isinstance(doc, dict):
        unknown = set(doc) - {"name", "limits"}
        if unknown or "limits" not in doc:
            raise SetupError(f"{p}: a limits YAML file is a mapping with 'limits:' (a list) and an optional 'name:'; "
                             f"got the keys {sorted(map(str, doc))}")
        name = str(doc.get("name") or name)
        doc = doc["limits"]
    if doc is None:
        doc = []
    if not isinstance(doc, list) or not all(isinstance(e, dict) for e in doc):
        raise SetupError(f"{p}: 'limits' must be a list of entries such as "
                         "{measure: Sd, lower: 22, upper: 33, d_min: 840, clause: rule 4.1}")
    rows = []
    for i, e in enumerate(doc, start=1):
        bad = set(map(str, e)) - {"measure", "lower", "upper", "d_min", "d_max", "clause"}
        if bad:
            raise SetupError(f"{p}: entry {i}: unknown key(s) {sorted(bad)} (measure, lower, upper, d_min, d_max, "
                             "clause)")
        rows.append({str(k): "" if v is None else v for k, v in e.items()})
    return name, rows


def _limit_from_row(p: Path, i: int, r: dict) -> Limit:
    """One :class:`Limit` from a CSV row or YAML entry ``r`` (numbers or their text; "" for none)."""

    def num(key, default):
        v = r.get(key, "")
        if isinstance(v, str) and v.strip() == "":
            return default
        if isinstance(v, bool):
            raise SetupError(f"{p}: data row {i}: {key} {v!r} is not a number [mm]")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise SetupError(f"{p}: data row {i}: {key} {v!r} is not a number [mm]") from None
        if not math.isfinite(x) and not (key == "d_max" and x == math.inf):
            raise SetupError(f"{p}: data row {i}: {key} {v!r} must be finite")
        return x

    try:
        return Limit(str(r.get("measure", "")).strip(), num("lower", None), num("upper", None), num("d_min", 0.0),
                     num("d_max", math.inf), str(r.get("clause") or "").strip() or f"user limits {p.name}", True)
    except SetupError as exc:
        if str(exc).startswith(f"{p}:"):
            raise
        raise SetupError(f"{p}: data row {i}: {exc}") from None


def check_measures(values: dict, diameter: float, limits: LimitSet = EN15313) -> dict[str, LimitCheck]:
    """Check ``values`` (``{"Sh": mm, "Sd": mm, "qR": mm}``, None where unknown) for a wheel of ``diameter`` [mm]."""
    if not (isinstance(diameter, (int, float)) and math.isfinite(diameter) and diameter > 0):
        raise SetupError(f"wheel diameter must be a positive number [mm], got {diameter!r}")
    out = {}
    for m in MEASURES:
        v = values.get(m)
        v = None if v is None or not math.isfinite(float(v)) else float(v)
        lim = limits.for_diameter(m, diameter)
        ok = None
        if lim is not None and v is not None:
            ok = (lim.lower is None or v >= lim.lower) and (lim.upper is None or v <= lim.upper)
        out[m] = LimitCheck(m, v, lim, ok)
    return out


def plausibility_flags(values: dict, diameter: float, *, tan_gamma_e=None, flange_contact_y=None,
                       limits: LimitSet = EN15313) -> tuple[str, ...]:
    """Flags for results a person should look at (module docstring); empty when all is plausible.

    Parameters
    ----------
    values : dict
        ``{"Sh", "Sd", "qR"}`` [mm] (None where unknown).
    diameter : float
        Wheel diameter [mm] (twice the nominal rolling radius when the file gives none).
    tan_gamma_e : float or None
        Equivalent conicity [-] (flagged above :data:`CONICITY_PLAUSIBLE_MAX`).
    flange_contact_y : float or None
        Lateral shift where flange contact starts [mm] (flagged within
        ±:data:`FLANGE_CONTACT_PLAUSIBLE_MIN`).
    """
    flags = [c.message() for c in check_measures(values, diameter, limits).values() if c.ok is False]
    if tan_gamma_e is not None and math.isfinite(tan_gamma_e) and tan_gamma_e > CONICITY_PLAUSIBLE_MAX:
        flags.append(f"equivalent conicity {tan_gamma_e:.3f} above {CONICITY_PLAUSIBLE_MAX:g}")
    if flange_contact_y is not None and math.isfinite(flange_contact_y) and \
            abs(flange_contact_y) <= FLANGE_CONTACT_PLAUSIBLE_MIN:
        flags.append(f"flange contact from y = {flange_contact_y:+.2f} mm, within "
                     f"±{FLANGE_CONTACT_PLAUSIBLE_MIN:g} mm of the centre")
    return tuple(flags)
