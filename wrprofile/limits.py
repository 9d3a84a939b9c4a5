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
           "check_measures", "plausibility_flags", "YAML_SUFFIXES", "CONICITY_PLAUSIBLE_MAX",
           "FLANGE_CONTACT_PLAUSIBLE_MIN", "MEASURES"]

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

    @property
    def confirmed(self) -> bool:
        """Whether every value of the set is confirmed against its source."""
        return all(lim.confirmed for lim in self.limits)

    def bounds(self, measure: str) -> bool:
        """Whether the set bounds ``measure`` at some wheel diameter (else checking it is no check)."""
        return any(lim.measure == measure for lim in self.limits)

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


#: File name endings :func:`read_limits` reads as YAML (anything else is read as CSV).
YAML_SUFFIXES = (".yaml", ".yml")
#: The keys of a limit (CSV columns, YAML entry keys).
_LIMIT_KEYS = ("measure", "lower", "upper", "d_min", "d_max", "clause")
#: Texts of an empty value (no bound; YAML's null spellings too).
_EMPTY = ("", "~", "null", "Null", "NULL")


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
    if p.suffix.lower() in (".csv", *YAML_SUFFIXES) or "/" in key or "\\" in key:
        raise SetupError(f"limits {key}: no such file (give the path of a CSV or YAML limits file, or "
                         f"{', '.join(LIMIT_SETS)})")
    raise SetupError(f"limits {spec!r}: neither a known set ({', '.join(LIMIT_SETS)}) nor a CSV or YAML file; a "
                     "CSV has the columns measure,lower,upper[,d_min,d_max,clause], a YAML file a list 'limits:' "
                     "of entries with those keys")


def read_limits(path) -> LimitSet:
    """A user limit set from CSV or YAML [mm].

    CSV: columns ``measure,lower,upper`` and optionally ``d_min,d_max,clause``; lines
    starting with ``#`` are comments.  YAML (``.yaml``/``.yml``, PyYAML): a mapping with an
    optional ``name`` and a list ``limits`` of entries with the same keys, or that list alone::

        name: house rules
        limits:
          - {measure: Sd, lower: 22, upper: 33, d_min: 840, clause: house rule 4.1}
          - {measure: qR, lower: 6.5}

    The YAML values are read as plain text and then as numbers, without YAML 1.1's implicit
    types (``1:40`` is not the base-60 number 100, ``0x16`` not 22); ``.inf`` is infinity.  An
    empty or missing ``lower``/``upper`` (or an infinite one) means unbounded;
    ``d_min``/``d_max`` default to all diameters.  Two limits of one measure whose diameter
    bands overlap are refused (only one could apply).  Values are taken as confirmed (they are
    yours).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")  # a byte-order mark (Excel's "CSV UTF-8") is not a column
    except UnicodeDecodeError:
        raise SetupError(f"{p}: a limits file must be UTF-8 text (CSV: measure,lower,upper,...; or YAML)") from None
    except OSError as exc:
        raise SetupError(f"{p}: cannot read the limits file ({exc.strerror or exc})") from None
    if p.suffix.lower() in YAML_SUFFIXES:
        name, rows, what = *_yaml_rows(p, text), "entry"
    else:
        name, rows, what = p.stem, _csv_rows(p, text), "data row"
    out = [_limit_from_row(p, f"{what} {i}", r) for i, r in enumerate(rows, start=1)]
    if not out:
        raise SetupError(f"{p}: no limits in the file")
    _refuse_overlaps(p, what, out)
    return LimitSet(name, tuple(out))


def _csv_rows(p: Path, text: str) -> list[dict]:
    """The data rows of a limits CSV as ``{column: text}`` (stdlib ``csv``)."""
    rows = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.DictReader(rows, restkey="\0extra")
    names = [f.strip() for f in reader.fieldnames or []]
    if not {"measure", "lower", "upper"} <= set(names):
        raise SetupError(f"{p}: a limits CSV needs the header columns measure,lower,upper (optional d_min,d_max,"
                         f"clause); got {reader.fieldnames}")
    unknown = [n for n in names if n not in _LIMIT_KEYS]
    if unknown:
        raise SetupError(f"{p}: unknown column(s) {unknown} in the header; the columns are {','.join(_LIMIT_KEYS)}")
    out = []
    for i, raw in enumerate(reader, start=1):
        if "\0extra" in raw:
            raise SetupError(f"{p}: data row {i} has more cells than the header ({len(names)} columns: "
                             f"{','.join(names)})")
        out.append({(k or "").strip(): (v or "").strip() for k, v in raw.items()})
    return out


def _yaml_loader():
    """PyYAML's ``BaseLoader`` (every scalar a text, no YAML 1.1 implicit types) refusing duplicate keys."""
    import yaml

    class Loader(yaml.BaseLoader):
        def construct_mapping(self, node, deep=False):
            seen: dict = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"the key {key!r} appears twice (lines {seen[key] + 1} and "
                        f"{key_node.start_mark.line + 1})", key_node.start_mark)
                seen[key] = key_node.start_mark.line
            return super().construct_mapping(node, deep=deep)

    return Loader


def _yaml_rows(p: Path, text: str) -> tuple[str, list[dict]]:
    """The name and the entries of a limits YAML file."""
    try:
        import yaml
    except ImportError:
        raise SetupError(f"{p}: reading limits from YAML needs PyYAML: pip install 'wrprofile[yaml]' (or pyyaml), "
                         "or give the limits as CSV (measure,lower,upper,d_min,d_max,clause)") from None
    try:
        doc = yaml.load(text, Loader=_yaml_loader())  # noqa: S506 - BaseLoader: text only, no objects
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
        if not isinstance(doc.get("name", ""), str):
            raise SetupError(f"{p}: 'name:' must be one text, got {doc['name']!r}")
        name = _text(doc.get("name")) or name
        doc = doc["limits"]
    if doc is None or doc in _EMPTY:
        doc = []
    if not isinstance(doc, list):
        hint = " (is it a CSV? then name it .csv)" if isinstance(doc, str) and "," in doc else ""
        raise SetupError(f"{p}: the limits must be a list of entries such as "
                         f"{{measure: Sd, lower: 22, upper: 33, d_min: 840, clause: rule 4.1}}, got "
                         f"{type(doc).__name__} {str(doc)[:60]!r}{hint}")
    rows = []
    for i, e in enumerate(doc, start=1):
        if not isinstance(e, dict):
            raise SetupError(f"{p}: entry {i} is {str(e)[:60]!r}, not a mapping such as "
                             "{measure: Sd, lower: 22, upper: 33}")
        bad = set(map(str, e)) - set(_LIMIT_KEYS)
        if bad:
            raise SetupError(f"{p}: entry {i}: unknown key(s) {sorted(bad)} ({', '.join(_LIMIT_KEYS)})")
        for k, v in e.items():
            if not isinstance(v, str):
                raise SetupError(f"{p}: entry {i}: {k} must be one value, got {v!r}")
        rows.append(dict(e))
    return name, rows


def _limit_from_row(p: Path, where: str, r: dict) -> Limit:
    """One :class:`Limit` from a CSV row or YAML entry ``r`` (texts; "" for none) at ``where``."""

    def num(key, default, unbounded=None):
        v = str(r.get(key, "")).strip()
        if v in _EMPTY:
            return default
        x = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf}.get(v.lower())
        if x is None:
            try:
                x = float(v)
            except ValueError:
                raise SetupError(f"{p}: {where}: {key} {v!r} is not a number [mm]") from None
        if unbounded is not None and x == unbounded:  # an infinite bound: no bound
            return default
        if not math.isfinite(x) and not (key == "d_max" and x == math.inf):
            raise SetupError(f"{p}: {where}: {key} {v!r} must be a finite number [mm] (leave it empty for none)")
        return x

    measure = str(r.get("measure", "")).strip()
    if measure in _EMPTY:
        raise SetupError(f"{p}: {where} has no measure (one of {', '.join(MEASURES)})")
    if measure not in MEASURES:
        near = [m for m in MEASURES if m.lower() == measure.lower()]
        raise SetupError(f"{p}: {where}: unknown measure {measure!r}; the measures are {', '.join(MEASURES)}"
                         + (f" (did you mean {near[0]}?)" if near else ""))
    try:
        return Limit(measure, num("lower", None, -math.inf), num("upper", None, math.inf), num("d_min", 0.0),
                     num("d_max", math.inf), _text(r.get("clause")) or f"user limits {p.name}", True)
    except SetupError as exc:
        if str(exc).startswith(f"{p}:"):
            raise
        raise SetupError(f"{p}: {where}: {exc}") from None


def _text(v) -> str:
    """A text value, "" for an empty one (YAML's null spellings included)."""
    t = str(v or "").strip()
    return "" if t in _EMPTY else t


def _refuse_overlaps(p: Path, what: str, limits: list) -> None:
    """Two limits of one measure whose diameter bands overlap: refused (:meth:`LimitSet.for_diameter`
    would take the first alone)."""
    for m in MEASURES:
        mine = sorted(((lim.d_min, lim.d_max, i) for i, lim in enumerate(limits, start=1) if lim.measure == m))
        for (a0, a1, ia), (b0, b1, ib) in zip(mine, mine[1:]):
            if b0 < a1:
                plural = "entries" if what == "entry" else f"{what}s"
                raise SetupError(f"{p}: {plural} {min(ia, ib)} and {max(ia, ib)} both bound {m} for wheel diameters "
                                 f"{b0:g}-{min(a1, b1):g} mm; give each diameter band one {m} limit")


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
