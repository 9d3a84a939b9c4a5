"""wrprofile: railway wheel-rail profile geometry.

Profiles in (standards and measured files), contact points for every lateral shift of
the wheelset, rolling-radius difference, equivalent conicity (EN 15302), Hertz contact,
curving and flange-climbing checks.  Units: mm, N, MPa, rad (see ``docs/conventions.md``).
"""

__version__ = "0.1.0"
