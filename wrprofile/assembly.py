"""The wheelset on the track: an immutable :class:`Setup` and the placement of each profile.

Conventions: ``docs/conventions.md`` (``docs/methods.md`` §1.2–1.3).  Track
frame: origin at the track centre line in the plane through the rail tops, ``y_t``
positive towards the right rail, ``z_t`` positive downwards.  Every profile is given in
its canonical (right-hand) frame; the left wheel and rail are mirrored (``y -> -y``)
into the track frame.

Placement of a rail (``docs/methods.md`` §1.3), one function per step:

1. :func:`incline` — rotate the upright profile by ``a = atan(1/n)`` about the crown so
   the head leans towards the track centre: ``y' = y cos a + z sin a``,
   ``z' = -y sin a + z cos a`` (skipped for a rail supplied already inclined; for a
   measured rail :func:`decide_rail_position` tells from its head whether it is);
2. :func:`level` — shift vertically so the highest point is at ``z = 0`` (the track
   plane rests on the rail tops);
3. :func:`gauge_point_of` — the gauge point, ``h_g`` below that top;
4. lateral placement — the two gauge points ``G`` apart, or (benchmark use) each rail's
   origin at ``rail_origin_offset`` from the track centre.

Wheels: the flange backs are at ``±B/2`` from the wheelset centre and each wheel's origin
(taping line) ``taping_offset`` further out, i.e. at ``±(B/2 + taping_offset)`` = ±750 mm
by default (the ``e0`` of Klingel's formula and EN 15302).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field, replace


from wrprofile._display import Display
from wrprofile.errors import ProfileError, ProfileKindError, SetupError
from wrprofile.profile import Profile

__all__ = [
    "Inclination",
    "parse_inclination",
    "Setup",
    "RailPlacement",
    "incline",
    "level",
    "gauge_point_of",
    "rail_placement",
    "DEFAULTS",
    "lateral_play",
    "RAIL_POSITIONS",
    "RailDecision",
    "decide_rail_position",
    "CANT_TOLERANCE_DEG",
    "r0_from_header",
]

#: Nominal values of ``docs/methods.md`` §1.3 [mm].
DEFAULTS = {
    "gauge": 1435.0,  # EN 13848 / TSI nominal track gauge
    "gauge_depth": 14.0,  # gauge measuring depth below the rail top (EN 13848-1)
    "flange_back": 1360.0,  # flange-back spacing (EN 13715 / UIC 510-2 nominal)
    "taping_offset": 70.0,  # flange back -> taping line (EN 13715)
    "r0": 460.0,  # nominal rolling radius, 920 mm wheels
}


@dataclass(frozen=True)
class Inclination:
    """Rail inclination (cant of the rail towards the track centre).

    Parameters
    ----------
    angle : float
        Rotation of each rail about its longitudinal axis [rad], head towards the track
        centre; ``atan(1/n)`` for ``1:n``.
    already_inclined : bool
        The rail data is supplied in the inclined position: no rotation is applied.
    label : str
        How the user gave it (``"1:40"``, ``"1.432deg"``, ``"inclined"``).
    """

    angle: float = math.atan(1 / 40)
    already_inclined: bool = False
    label: str = "1:40"

    def __post_init__(self):
        if not math.isfinite(self.angle) or abs(self.angle) > math.radians(10):
            raise SetupError(f"rail inclination {self.label!r} = {self.angle!r} rad is not a plausible cant (|a| <= 10 deg)")

    @property
    def applied_angle(self) -> float:
        """The rotation actually applied to the rail profile [rad] (0 when already inclined)."""
        return 0.0 if self.already_inclined else self.angle

    def __str__(self) -> str:
        return "already inclined (no rotation)" if self.already_inclined else self.label


_RATIO = re.compile(r"^\s*1\s*:\s*([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?)\s*$")
_ANGLE = re.compile(r"^\s*([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?)\s*(deg|rad|°)?\s*$")


def parse_inclination(text: "str | float | Inclination") -> Inclination:
    """Parse a rail inclination: ``"1:40"``, ``"1:20"``, ``"none"``, ``"1.432deg"``, ``"0.025rad"``, ``"inclined"``.

    A Python number is an angle in radians; a string needs its unit (``deg``/``rad``) or
    the ``1:n`` form.  ``"none"``/``"vertical"``/``"0"`` mean an upright rail;
    ``"inclined"`` means the rail data is already in the inclined position.  A negative
    angle leans the head away from the track centre (allowed, unusual).

    Raises
    ------
    SetupError
        A string that does not parse, with the accepted forms.
    """
    if isinstance(text, Inclination):
        return text
    if isinstance(text, (int, float)):
        return Inclination(float(text), label=f"{float(text):g}rad")
    s = str(text).strip().lower()
    if s in ("none", "vertical", "upright", "0"):
        return Inclination(0.0, label="none")
    if s in ("inclined", "already-inclined", "already_inclined"):
        return Inclination(0.0, already_inclined=True, label="inclined")
    m = _RATIO.match(s)
    if m:
        n = float(m.group(1))
        if n <= 0:
            raise SetupError(f"rail inclination {text!r}: the ratio 1:n needs n > 0")
        return Inclination(math.atan(1.0 / n), label=f"1:{m.group(1)}")
    m = _ANGLE.match(s)
    if m and m.group(2):
        value = float(m.group(1))
        angle = math.radians(value) if m.group(2) in ("deg", "°") else value
        return Inclination(angle, label=s)
    raise SetupError(
        f"cannot parse rail inclination {text!r}: use 1:n (e.g. 1:40, 1:20), an angle with unit "
        "(1.432deg, 0.025rad), 'none' for upright rails or 'inclined' for rail data already inclined"
    )


@dataclass(frozen=True, eq=False)
class Setup(Display):
    """A wheelset on a track: four profiles and the assembly dimensions.

    Parameters
    ----------
    wheel_left, wheel_right, rail_left, rail_right : Profile
        Canonical (right-hand) profiles; the left ones are mirrored into the track frame.
    gauge : float
        Track gauge ``G`` between the gauge points [mm] (default 1435).
    gauge_depth : float
        Gauge measuring depth ``h_g`` below the rail top [mm] (default 14).
    inclination : Inclination or str
        Rail inclination (default 1:40), see :func:`parse_inclination`.
    flange_back : float
        Flange-back spacing ``B`` [mm] (default 1360).
    taping_offset : float
        Flange back -> wheel profile origin (taping line) [mm] (default 70).
    r0_left, r0_right : float
        Nominal rolling radius of each wheel at its profile origin [mm] (default 460).
    rail_left_inclined, rail_right_inclined : bool or None
        Per rail: True when its data are already in the inclined position (no rotation),
        False when upright (the inclination is applied); None (default) follows
        ``inclination.already_inclined``.  :func:`decide_rail_position` decides it for a
        measured rail.
    rail_origin_offset : float or None
        If given, each rail's profile origin is put at this distance from the track
        centre [mm] instead of placing the rails by gauge (EN 15302:2008 benchmark:
        750 mm with rails already inclined).

    Raises
    ------
    SetupError, ProfileKindError
        Wheels and rails swapped, or implausible dimensions.
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    wheel_left: Profile
    wheel_right: Profile
    rail_left: Profile
    rail_right: Profile
    gauge: float = DEFAULTS["gauge"]
    gauge_depth: float = DEFAULTS["gauge_depth"]
    inclination: Inclination = field(default_factory=Inclination)
    flange_back: float = DEFAULTS["flange_back"]
    taping_offset: float = DEFAULTS["taping_offset"]
    r0_left: float = DEFAULTS["r0"]
    r0_right: float = DEFAULTS["r0"]
    rail_origin_offset: float | None = None
    rail_left_inclined: bool | None = None
    rail_right_inclined: bool | None = None

    def __post_init__(self):
        object.__setattr__(self, "inclination", parse_inclination(self.inclination))
        for name in ("wheel_left", "wheel_right", "rail_left", "rail_right"):
            p = getattr(self, name)
            want = name.split("_")[0]
            if isinstance(p, (str, os.PathLike)):  # a standard name or a file (wrprofile.load)
                from wrprofile.loading import as_profile

                p = as_profile(p, kind=want).with_side(name.split("_")[1])
                object.__setattr__(self, name, p)
            if not isinstance(p, Profile):
                raise SetupError(f"{name} must be a Profile, a standard name or a file, got {type(p).__name__}")
            if p.kind != want:
                raise ProfileKindError(f"{name}: {p.label} is a {p.kind} profile, but a {want} is expected here")
        for name, lo, hi in (
            ("gauge", 500.0, 2500.0),
            ("gauge_depth", 0.0, 40.0),
            ("flange_back", 500.0, 2500.0),
            ("taping_offset", 0.0, 200.0),
            ("r0_left", 100.0, 1000.0),
            ("r0_right", 100.0, 1000.0),
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo < v < hi):
                raise SetupError(f"{name} = {v!r} mm is outside the plausible range ({lo:g}, {hi:g}) mm")
        if self.rail_origin_offset is not None and not (100.0 < self.rail_origin_offset < 1250.0):
            raise SetupError(f"rail_origin_offset = {self.rail_origin_offset!r} mm is outside (100, 1250) mm")
        if self.rail_origin_offset is None:
            self._check_fit()

    def _check_fit(self) -> None:
        """The wheelset must fit between the rails: ``SR = B + Sd_L + Sd_R < G`` (``docs/methods.md`` §1.4).

        Skipped where a flange thickness cannot be measured (flangeless test wheels).
        """
        from wrprofile.errors import WrProfileError
        from wrprofile.measures import flange_thickness

        try:
            sr = self.flange_back + flange_thickness(self.wheel_left) + flange_thickness(self.wheel_right)
        except WrProfileError:
            return
        if sr >= self.gauge:
            raise SetupError(
                f"the wheelset does not fit the track: SR = B + Sd_left + Sd_right = {sr:.2f} mm is not less than the "
                f"gauge {self.gauge:g} mm (flange-back spacing {self.flange_back:g} mm); check --gauge and --flange-back"
            )

    @classmethod
    def from_profiles(cls, wheel="S1002", rail="60E1", *, wheel_right=None, rail_right=None, **kwargs) -> "Setup":
        """A setup from one wheel and one rail (used on both sides, mirrored), or four profiles.

        Each profile is a :class:`Profile`, a standard name (``"S1002"``, ``"60E1"``) or a
        file path (:func:`wrprofile.load`): ``Setup.from_profiles("S1002", "60E1")``.
        """
        if not isinstance(wheel, Profile) or not isinstance(rail, Profile) \
                or not all(isinstance(p, Profile) for p in (wheel_right, rail_right) if p is not None):
            from wrprofile.loading import as_profile

            wheel, rail = as_profile(wheel, kind="wheel"), as_profile(rail, kind="rail")
            wheel_right = None if wheel_right is None else as_profile(wheel_right, kind="wheel")
            rail_right = None if rail_right is None else as_profile(rail_right, kind="rail")
        wr = wheel_right if wheel_right is not None else wheel
        rr = rail_right if rail_right is not None else rail
        return cls(wheel.with_side("left"), wr.with_side("right"), rail.with_side("left"), rr.with_side("right"), **kwargs)

    @classmethod
    def default(cls, **kwargs) -> "Setup":
        """S1002 wheels on 60E1 rails at 1:40, gauge 1435, B = 1360, r0 = 460 mm (``docs/methods.md`` §1.3)."""
        from wrprofile.standards import standard_profile

        return cls.from_profiles(standard_profile("S1002"), standard_profile("60E1"), **kwargs)

    def replace(self, **changes) -> "Setup":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    @property
    def wheel_origin_offset(self) -> float:
        """Distance of each wheel's profile origin from the wheelset centre, ``B/2 + taping_offset`` [mm]."""
        return 0.5 * self.flange_back + self.taping_offset

    @property
    def e0(self) -> float:
        """Half the lateral distance between the nominal contact points (taping lines) [mm]."""
        return self.wheel_origin_offset

    @property
    def r0(self) -> float:
        """Mean nominal rolling radius [mm]."""
        return 0.5 * (self.r0_left + self.r0_right)

    @staticmethod
    def _side(side: str) -> str:
        if side not in ("left", "right"):
            raise SetupError(f"side must be 'left' or 'right', got {side!r}")
        return side

    def wheel(self, side: str) -> Profile:
        """The wheel profile of ``side`` ("left" or "right")."""
        return self.wheel_right if self._side(side) == "right" else self.wheel_left

    def rail(self, side: str) -> Profile:
        """The rail profile of ``side`` ("left" or "right")."""
        return self.rail_right if self._side(side) == "right" else self.rail_left

    def r0_of(self, side: str) -> float:
        """Nominal rolling radius of ``side``'s wheel [mm]."""
        return self.r0_right if self._side(side) == "right" else self.r0_left

    def rail_data_inclined(self, side: str) -> bool:
        """Whether the ``side`` rail's data are already in the inclined position (no rotation)."""
        flag = self.rail_right_inclined if self._side(side) == "right" else self.rail_left_inclined
        return self.inclination.already_inclined if flag is None else bool(flag)

    def _inclination_text(self) -> str:
        text = str(self.inclination)
        if self.inclination.already_inclined or self.inclination.angle == 0.0:
            return text
        flags = [self.rail_data_inclined(s) for s in ("left", "right")]
        if all(flags):
            return f"{text} (both rails' data already inclined: not rotated)"
        if any(flags):
            return f"{text} ({'left' if flags[0] else 'right'} rail's data already inclined: not rotated)"
        return text

    def rail_angle(self, side: str) -> float:
        """The rotation applied to the ``side`` rail profile [rad] (0 when its data are already inclined)."""
        return 0.0 if self.rail_data_inclined(side) else float(self.inclination.angle)

    def describe(self) -> dict:
        """The setup as plain values (for JSON summaries and file headers)."""
        return {
            "wheel_left": self.wheel_left.name,
            "wheel_right": self.wheel_right.name,
            "rail_left": self.rail_left.name,
            "rail_right": self.rail_right.name,
            "gauge_mm": self.gauge if self.rail_origin_offset is None else None,
            "gauge_depth_mm": self.gauge_depth,
            "inclination": self._inclination_text(),
            "inclination_rad": self.inclination.applied_angle,
            "flange_back_mm": self.flange_back,
            "taping_offset_mm": self.taping_offset,
            "r0_left_mm": self.r0_left,
            "r0_right_mm": self.r0_right,
            "rail_origin_offset_mm": self.rail_origin_offset,
            "rail_left_rotation_rad": self.rail_angle("left"),
            "rail_right_rotation_rad": self.rail_angle("right"),
            "rail_placement": "by profile origin" if self.rail_origin_offset is not None else "by gauge",
            "effective_gauge_mm": self.effective_gauge(),
            **self._smoothing_record(),
        }

    def _smoothing_record(self) -> dict:
        """``{"smoothing": {slot: Profile.smoothing_info}}`` for the measured profiles (none: ``{}``)."""
        out = {slot: getattr(self, slot).smoothing_info
               for slot in ("wheel_left", "wheel_right", "rail_left", "rail_right")
               if not getattr(self, slot).analytic}
        return {"smoothing": out} if out else {}

    def effective_gauge(self) -> float:
        """Distance between the gauge points of the placed rails [mm].

        The nominal ``gauge`` when the rails are placed by gauge; with
        ``rail_origin_offset`` whatever the profiles' origins give (EN 15302 benchmark:
        about 1435.2 mm), NaN where a rail has no gauge point.
        """
        if self.rail_origin_offset is None:
            return float(self.gauge)
        left, right = rail_placement(self, "left"), rail_placement(self, "right")
        return float(left.offset + left.gauge_point_y + right.offset + right.gauge_point_y)


# ---------------------------------------------------------------------- rail placement
@dataclass(frozen=True)
class RailPlacement:
    """Where one rail sits: its canonical point ``(y, z)`` goes to the track frame as

    ``y_t = sign * (offset + y cos a + z sin a)``, ``z_t = -y sin a + z cos a + dz``

    with ``sign`` +1 for the right rail and -1 for the left one.

    Attributes
    ----------
    angle : float  rotation applied [rad]
    dz : float  vertical shift putting the highest point at ``z = 0`` [mm]
    offset : float  lateral distance of the profile origin from the track centre [mm]
    gauge_point_y : float  gauge point in the inclined, levelled profile frame [mm]
    top_y : float  lateral position of the highest point, inclined frame [mm]
    """

    angle: float
    dz: float
    offset: float
    gauge_point_y: float
    top_y: float

    def to_track(self, y, z, sign: float):
        """Canonical rail coordinates -> track frame ``(y_t, z_t)`` [mm]."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        return sign * (self.offset + y * c + z * s), -y * s + z * c + self.dz

    def direction_to_track(self, dy, dz, sign: float):
        """A direction (tangent) vector, canonical -> track frame."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        return sign * (dy * c + dz * s), -dy * s + dz * c


def incline(rail: Profile, inclination: Inclination, *, already_inclined: bool | None = None) -> Profile:
    """Step 1: the rail rotated by the inclination about its origin (``docs/methods.md`` §1.3).

    ``already_inclined`` (None: ``inclination.already_inclined``) skips the rotation.
    """
    inclined = inclination.already_inclined if already_inclined is None else already_inclined
    a = 0.0 if inclined else inclination.angle
    if a == 0.0:
        return rail
    if not (rail.analytic or rail.smoothing == 0):
        # rotate dense points of the smooth curve (interpolated), not the raw points, so the
        # rotated rail has exactly the smoothed shape and needs no second smoothing fit
        rail = rail.resample(0.02)
    return rail.rotated(a, step=f"inclined {inclination.label} ({a:.9g} rad) towards the track centre")


def level(rail: Profile) -> tuple[Profile, float]:
    """Step 2: shift so that the highest point (smallest ``z``) is at ``z = 0``.

    The highest point is :func:`wrprofile.measures.highest_point`.  Returns the levelled
    profile and the shift ``dz`` [mm] applied.
    """
    from wrprofile.measures import highest_point

    dz = -float(highest_point(rail)[1])
    return (rail.translated(dz=dz) if dz != 0.0 else rail), dz


def gauge_point_of(rail: Profile, depth: float) -> float:
    """Step 3: lateral position of the gauge point of a levelled rail [mm].

    The point of the gauge face nearest the track centre (smallest ``y``) between the
    top and ``depth`` below it (``docs/methods.md`` §1.3); computed by
    :func:`wrprofile.measures.gauge_point`.
    """
    from wrprofile.measures import gauge_point

    return float(gauge_point(rail, depth=depth)[0])


def rail_placement(setup: Setup, side: str) -> RailPlacement:
    """Steps 1–4 for one rail of ``setup`` (``side`` = ``"left"`` or ``"right"``).

    Cached by the rail's curve and the setup values the steps use (a fleet places the same
    rail for every pair).
    """
    rail = setup.rail(side)
    key = (rail.content_key, rail.kind, setup.inclination.angle, bool(setup.rail_data_inclined(side)),
           setup.rail_angle(side), setup.rail_origin_offset, setup.gauge_depth, setup.gauge)
    hit = _PLACEMENTS.get(key)
    if hit is None:
        hit = _rail_placement(setup, side)
        if len(_PLACEMENTS) >= 64:
            _PLACEMENTS.pop(next(iter(_PLACEMENTS)))
        _PLACEMENTS[key] = hit
    return hit


_PLACEMENTS: dict = {}


def _rail_placement(setup: Setup, side: str) -> RailPlacement:
    rail = setup.rail(side)
    inclined = incline(rail, setup.inclination, already_inclined=setup.rail_data_inclined(side))
    levelled, dz = level(inclined)
    if setup.rail_origin_offset is not None:
        # placed by its origin: the gauge point is only reported, and may not exist
        # (rail data that stops less than h_g below the top)
        offset = setup.rail_origin_offset
        try:
            gp = gauge_point_of(levelled, setup.gauge_depth)
        except ProfileError:
            gp = float("nan")
    else:
        try:
            gp = gauge_point_of(levelled, setup.gauge_depth)
        except ProfileError as exc:
            raise SetupError(
                f"{side} rail: cannot place it by gauge: {exc}; give --rail-origin-offset instead"
            ) from None
        offset = 0.5 * setup.gauge - gp
    from wrprofile.measures import highest_point

    return RailPlacement(setup.rail_angle(side), dz, offset, gp, float(highest_point(levelled)[0]))


def lateral_play(setup: Setup) -> float:
    """Lateral play ``TG − SR`` of a wheelset in its track [mm] (``docs/methods.md`` §1.4, §3.6).

    ``TG`` is the distance between the gauge points of the two placed rails (the nominal
    gauge when the rails are placed by gauge); ``SR = B + Sd_left + Sd_right`` with the
    flange thicknesses of :func:`wrprofile.measures.flange_thickness`.  It sets the
    reference amplitude of EN 14363 / the TSIs (:func:`wrprofile.conicity.reference_amplitude`).

    Raises
    ------
    SetupError
        A rail without a gauge point (data ending less than ``h_g`` below the top).
    """
    from wrprofile.measures import flange_thickness

    tg = 0.0
    for side in ("left", "right"):
        pl = rail_placement(setup, side)
        if not math.isfinite(pl.gauge_point_y):
            raise SetupError(f"{side} rail {setup.rail(side).label}: no gauge point {setup.gauge_depth:g} mm below "
                             "the top, so TG - SR is unknown; give the reference amplitude explicitly")
        tg += pl.offset + pl.gauge_point_y
    sr = setup.flange_back + flange_thickness(setup.wheel_left) + flange_thickness(setup.wheel_right)
    return tg - sr


# ---------------------------------------------------------------------- upright or inclined data
#: How a rail's data may be positioned: decided from its head, or given.
RAIL_POSITIONS: tuple[str, ...] = ("auto", "upright", "inclined")
#: A cant estimate within this many degrees — or a quarter of the nominal inclination, if
#: larger — of 0 (upright) or of the nominal inclination (inclined) decides the reading.
CANT_TOLERANCE_DEG = 0.25


@dataclass(frozen=True)
class RailDecision:
    """Whether a rail's data are upright or already inclined, and why (:func:`decide_rail_position`).

    Attributes
    ----------
    inclined : bool
        True: the data are already in the inclined position and are not rotated.
    text : str
        The decision in one sentence (printed by the CLI, recorded in results).
    warning : str or None
        One line when the estimate is ambiguous or impossible, naming both readings' effect.
    cant_deg : float
        The estimated cant [deg] (NaN when not estimated).
    """

    inclined: bool
    text: str
    warning: str | None = None
    cant_deg: float = math.nan


def _ratio(deg: float) -> str:
    return "upright" if abs(deg) < 0.01 else f"1:{1.0 / math.tan(math.radians(abs(deg))):.1f}"


def decide_rail_position(rail: Profile, inclination: Inclination, position: str = "auto") -> RailDecision:
    """Decide whether ``rail``'s data are upright or already in the inclined track position.

    * ``position="upright"`` / ``"inclined"`` (CLI ``--rail-upright`` / ``--rail-inclined``)
      is taken as given; so is an ``inclination`` of ``"inclined"``.
    * A standard (analytic) rail is defined upright (EN 13674-1): the inclination is applied.
    * An inclination of 0 leaves nothing to decide.
    * A measured rail: its cant ``c`` is estimated from the head
      (:func:`wrprofile.measures.estimate_rail_cant`, a rigid fit of the closest nominal
      head).  With ``a`` the nominal inclination and the tolerance
      ``tol = max(CANT_TOLERANCE_DEG, a/4)``: ``|c| <= tol`` is upright (``a`` applied),
      ``|c - a| <= tol`` already inclined (not rotated).  Otherwise the estimate is
      ambiguous (a worn head, another inclination): the closer reading is used and a
      warning gives the cant the rail would have in the track under each reading.  When
      the cant cannot be estimated the rail is read as upright (the nominal inclination
      applied) with a warning.

    Raises
    ------
    SetupError
        An unknown ``position``.
    """
    if position not in RAIL_POSITIONS:
        raise SetupError(f"rail position must be one of {', '.join(RAIL_POSITIONS)}, got {position!r}")
    a = math.degrees(inclination.angle)
    label = inclination.label
    if position == "inclined" or inclination.already_inclined:
        return RailDecision(True, f"{rail.label}: already inclined (given): no rotation")
    if position == "upright":
        return RailDecision(False, f"{rail.label}: upright (given): inclined {label} ({a:.3f}°)")
    if rail.analytic:
        return RailDecision(False, f"{rail.label}: standard profile, defined upright: inclined {label}")
    if inclination.angle == 0.0:
        return RailDecision(False, f"{rail.label}: inclination {label}: no rotation either way")
    from wrprofile.errors import WrProfileError
    from wrprofile.measures import estimate_rail_cant

    try:
        est = estimate_rail_cant(rail)
    except WrProfileError as exc:
        return RailDecision(
            False, f"{rail.label}: cant not estimated: read as upright, inclined {label}",
            f"{rail.label}: the cant of the measured rail cannot be estimated ({exc}); read as upright and inclined "
            f"{label} (the rail stands at {a:.3f}° in the track) - if the data are already in track position it "
            "would stand as measured: give --rail-inclined or --rail-upright")
    c = est.degrees
    tol = max(CANT_TOLERANCE_DEG, abs(a) / 4.0)
    what = est.describe()
    if abs(c) <= tol:
        return RailDecision(False, f"{rail.label}: {what}: the data are upright, inclined {label}", None, c)
    if abs(c - a) <= tol:
        return RailDecision(True, f"{rail.label}: {what}: the data are already inclined ({label}), no rotation",
                            None, c)
    inclined = abs(c - a) < abs(c)
    choice = "already inclined, no rotation" if inclined else f"upright, inclined {label}"
    warning = (f"{rail.label}: ambiguous cant: {what} is neither upright nor {label} (within {tol:.2f}°); read as "
               f"{choice} - the rail stands at {c:+.3f}° ({_ratio(c)}) in the track if already inclined, at "
               f"{c + a:+.3f}° ({_ratio(c + a)}) if upright; give --rail-inclined or --rail-upright to decide")
    return RailDecision(inclined, f"{rail.label}: {what}: ambiguous, read as {choice}", warning, c)


def r0_from_header(wheel: Profile) -> float | None:
    """Nominal rolling radius [mm] from the wheel diameter its file's header gives, else None.

    Half the ``wheel_diameter_mm`` fact (:attr:`wrprofile.profile.Provenance.facts`; the
    MiniProf ``DiameterTaperline``, the diameter at the taping line, which is the profile
    origin, so ``r = r0 + z`` holds with it).
    """
    d = wheel.provenance.fact("wheel_diameter_mm")
    if d is None:
        return None
    try:
        v = float(d)
    except ValueError:
        return None
    return 0.5 * v if math.isfinite(v) and 200.0 < v < 2000.0 else None
