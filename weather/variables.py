"""The one registry of canonical variables, their units, CF names, QC ranges and aliases.

Every reader maps its source columns onto these names; everything downstream
speaks only canonical names and canonical units.

Direction conventions
---------------------
``wave_dir`` and ``wind_dir`` are the direction the waves / wind come FROM,
clockwise from true north (meteorological convention). ``current_dir`` is the
direction the current flows TOWARDS, clockwise from true north (oceanographic
convention), as current meters and ocean models report it.

Periods
-------
ECMWF ``mwp`` ("mean wave period") is the inverse-moment period Tm-1,0, like
CMEMS ``VTM10``: neither maps to a canonical period by default (map one with
``--map tm01=mwp`` if that approximation suits). ECMWF ``mp1`` is Tm01 and
``mp2`` is Tm02 = ``tz``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "Variable",
    "VARIABLES",
    "CANONICAL",
    "canonical_name",
    "unit_factor",
    "normalise_header",
]


@dataclass(frozen=True)
class Variable:
    """A canonical variable.

    Attributes
    ----------
    name : canonical short name (``hs``).
    units : canonical units (CF/UDUNITS spelling).
    standard_name : CF standard name.
    long_name : human-readable name.
    valid_min, valid_max : QC range; values outside are flagged, not dropped.
    max_inclusive : whether ``valid_max`` itself is valid (False for directions: [0, 360)).
    min_exclusive : whether ``valid_min`` itself is invalid (True for periods: > 0).
    aliases : source names (compared after :func:`normalise_header`).
    """

    name: str
    units: str
    standard_name: str
    long_name: str
    valid_min: float
    valid_max: float
    max_inclusive: bool = True
    min_exclusive: bool = False
    aliases: tuple[str, ...] = field(default=())

    def valid(self, values: np.ndarray) -> np.ndarray:
        """Boolean mask of values inside the QC range (NaN is not valid)."""
        v = np.asarray(values, dtype=float)
        lo = v > self.valid_min if self.min_exclusive else v >= self.valid_min
        hi = v <= self.valid_max if self.max_inclusive else v < self.valid_max
        return lo & hi

    def qc_sql(self, column: str) -> str:
        """SQL predicate that is true when ``column`` is inside the QC range."""
        lo = ">" if self.min_exclusive else ">="
        hi = "<=" if self.max_inclusive else "<"
        return f"({column} {lo} {self.valid_min!r} AND {column} {hi} {self.valid_max!r})"


_PERIOD: dict[str, Any] = dict(valid_min=0.0, valid_max=40.0, min_exclusive=True)
_DIRECTION: dict[str, Any] = dict(valid_min=0.0, valid_max=360.0, max_inclusive=False)

VARIABLES: dict[str, Variable] = {
    v.name: v
    for v in [
        Variable(
            "hs",
            "m",
            "sea_surface_wave_significant_height",
            "significant wave height",
            0.0,
            30.0,
            aliases=(
                "swh",
                "hs",
                "hm0",
                "vhm0",
                "wvht",
                "significant_wave_height",
                "significant_wave_height_0",
                "significant wave height",
                "significant height of combined wind waves and swell",
                "h_s",
                "hsig",
            ),
        ),
        Variable(
            "tp",
            "s",
            "sea_surface_wave_period_at_variance_spectral_density_maximum",
            "peak wave period",
            **_PERIOD,
            aliases=(
                "pp1d",
                "tp",
                "vtpk",
                "dpd",
                "peak_period",
                "peak_period_0",
                "peak wave period",
                "peak period",
                "t_p",
                "perpw",
            ),
        ),  # NWS/WW3 GRIB: peak period of the primary wave
        Variable(
            "tz",
            "s",
            "sea_surface_wave_zero_upcrossing_period",
            "zero up-crossing wave period",
            **_PERIOD,
            aliases=(
                "tz",
                "vtm02",
                "mp2",
                "apd",
                "tm02",
                "tm2",
                "zero-up-crossing period",
                "zero_up_crossing_period",
                "zero up-crossing period",
                "mean zero-crossing wave period",
                "t_z",
                "t02",
            ),
        ),
        Variable(
            "tm01",
            "s",
            "sea_surface_wave_mean_period_from_variance_spectral_density_first_frequency_moment",
            "mean wave period (first moment)",
            **_PERIOD,
            aliases=(
                "tm01",
                "mp1",
                "tm1",
                "t01",
                "vtm01",
                "mean wave period based on first moment",
            ),
        ),
        Variable(
            "wave_dir",
            "degree",
            "sea_surface_wave_from_direction",
            "mean wave direction (from)",
            **_DIRECTION,
            aliases=(
                "mwd",
                "vmdr",
                "wave_dir",
                "mean_wave_direction",
                "mean_wave_direction_0",
                "mean wave direction",
                "dirm",
                "thq",
                "wave direction",
                "mdir",
                "dirpw",
            ),
        ),  # NWS/WW3 GRIB: direction of the primary wave
        Variable(
            "wind_speed",
            "m s-1",
            "wind_speed",
            "wind speed at 10 m",
            0.0,
            75.0,
            aliases=(
                "wind_speed",
                "ws",
                "ws10",
                "wspd",
                "u10m",
                "w10",
                "wind_speed_10m",
                "wind speed",
                "wind speed at 10 m",
                "ff",
                "windspeed",
                "wind",
                "10si",
                "si10",
            ),
        ),  # GRIB short names (NWS wind, ECMWF 10si)
        # wind at other heights (docs/methods.md 8 wind at height): NORA10's W50..W150, ERA5's 100 m wind
        *(
            Variable(
                f"wind_speed_{z}m",
                "m s-1",
                "wind_speed",
                f"wind speed at {z} m",
                0.0,
                90.0,
                aliases=(
                    f"wind_speed_{z}m",
                    f"w{z}",
                    f"ws{z}",
                    f"wind_speed_{z}",
                    f"ff{z}",
                    *((f"si{z}", f"{z}si") if z == 100 else ()),
                ),
            )
            for z in (50, 80, 100, 150)
        ),
        Variable(
            "wind_dir",
            "degree",
            "wind_from_direction",
            "wind direction (from)",
            **_DIRECTION,
            aliases=(
                "wind_dir",
                "wdir",
                "wd",
                "d10",
                "wind_direction",
                "wind_direction_10m",
                "wind direction",
                "dd",
            ),
        ),
        Variable(
            "current_speed",
            "m s-1",
            "sea_water_speed",
            "current speed",
            0.0,
            10.0,
            aliases=("current_speed", "cs", "sea_water_speed", "current speed", "cspd"),
        ),
        Variable(
            "current_dir",
            "degree",
            "direction_of_sea_water_velocity",
            "current direction (towards)",
            **_DIRECTION,
            aliases=("current_dir", "cdir", "direction_of_sea_water_velocity", "current direction"),
        ),
        Variable(
            "swell_hs",
            "m",
            "sea_surface_swell_wave_significant_height",
            "swell significant wave height",
            0.0,
            30.0,
            aliases=("swell_hs", "shts", "hs_swell", "vhm0_sw1", "swell significant height"),
        ),
        Variable(
            "swell_tp",
            "s",
            "sea_surface_swell_wave_period_at_variance_spectral_density_maximum",
            "swell peak period",
            **_PERIOD,
            aliases=("swell_tp", "tp_swell", "vtpk_sw1", "swell peak period"),
        ),
        Variable(
            "wind_sea_hs",
            "m",
            "sea_surface_wind_wave_significant_height",
            "wind-sea significant wave height",
            0.0,
            30.0,
            aliases=("wind_sea_hs", "shww", "hs_sea", "vhm0_ww", "wind sea significant height"),
        ),
        # water levels (docs/tides.md, METHODS 15): heights above the datum the file or the user
        # states (recorded with the source and with each tidal fit). ``tide`` is the astronomical
        # part above the same datum (its mean level included), ``surge = water_level - tide``.
        Variable(
            "water_level",
            "m",
            "water_surface_height_above_reference_datum",
            "water level above the stated datum",
            -30.0,
            30.0,
            aliases=(
                "water_level",
                "water level",
                "wl",
                "sea_level",
                "sea level",
                "slev",
                "sea_surface_height",
                "sea_surface_height_above_reference_datum",
                "sea_surface_height_above_chart_datum",
                "water_surface_height_above_reference_datum",
                "water_surface_height",
            ),
        ),
        # CF has tidal_sea_surface_height_above_<datum> for named datums only; this follows the
        # pattern for the stated datum
        Variable(
            "tide",
            "m",
            "tidal_sea_surface_height_above_reference_datum",
            "astronomical tide above the stated datum",
            -30.0,
            30.0,
            aliases=(
                "tide",
                "astronomical_tide",
                "astronomical tide",
                "tidal_elevation",
                "tide_prediction",
                "prediction",
                "predicted",
            ),
        ),
        Variable(
            "surge",
            "m",
            "non_tidal_elevation_of_sea_surface_height",
            "non-tidal residual (surge)",
            -10.0,
            10.0,
            aliases=(
                "surge",
                "storm_surge",
                "storm surge",
                "non_tidal_residual",
                "non-tidal residual",
                "ntr",
                "residual",
            ),
        ),
    ]
}

#: canonical names in registry order (the store's column order)
CANONICAL: tuple[str, ...] = tuple(VARIABLES)


def normalise_header(name: str) -> str:
    """Lower-case a source column name and strip a trailing unit in brackets.

    ``"significant wave height (m)"`` -> ``"significant wave height"``;
    ``"Significant wave height(m)"`` -> ``"significant wave height"``.
    """
    s = str(name).strip().lower()
    s = re.sub(r"\s*[\(\[][^\)\]]*[\)\]]\s*$", "", s)
    return re.sub(r"\s+", " ", s).strip()


def header_units(name: str) -> str | None:
    """The units written in brackets at the end of a header, if any (``"m"``, ``"m/s"``)."""
    m = re.search(r"[\(\[]([^\)\]]*)[\)\]]\s*$", str(name).strip())
    return m.group(1).strip() if m else None


_ALIASES: dict[str, str] = {}
for _v in VARIABLES.values():
    _ALIASES[_v.name] = _v.name
    # a CF standard name shared by several heights (wind_speed) stands for its first (10 m) one
    _ALIASES.setdefault(_v.standard_name, _v.name)
    for _a in _v.aliases:
        _ALIASES[normalise_header(_a)] = _v.name


def canonical_name(source_name: str) -> str | None:
    """Canonical variable a source name (short name, CF standard name, CSV header) stands for."""
    return _ALIASES.get(normalise_header(source_name))


# Conversion factors to canonical units, by normalised unit spelling.
_UNIT_FACTORS: dict[str, dict[str, float]] = {
    "m": {
        "m": 1.0,
        "meter": 1.0,
        "meters": 1.0,
        "metre": 1.0,
        "metres": 1.0,
        "cm": 0.01,
        "mm": 0.001,
        "ft": 0.3048,
        "feet": 0.3048,
    },
    "s": {"s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0},
    "degree": {
        "degree": 1.0,
        "degrees": 1.0,
        "deg": 1.0,
        "degt": 1.0,
        "degree true": 1.0,
        "degrees true": 1.0,
        "degree_true": 1.0,
        "degrees_true": 1.0,
        "°": 1.0,
        "degree_north": 1.0,
        "rad": 180.0 / np.pi,
        "radian": 180.0 / np.pi,
    },
    "m s-1": {
        "m s-1": 1.0,
        "m/s": 1.0,
        "m s**-1": 1.0,
        "ms-1": 1.0,
        "m.s-1": 1.0,
        "mps": 1.0,
        "kn": 0.514444,
        "kt": 0.514444,
        "kts": 0.514444,
        "knot": 0.514444,
        "knots": 0.514444,
        "km/h": 1 / 3.6,
        "kmh": 1 / 3.6,
        "km h-1": 1 / 3.6,
        "cm/s": 0.01,
        "cm s-1": 0.01,
        "mph": 0.44704,
    },
}


def unit_factor(variable: str, units: str | None) -> float:
    """Factor that converts ``units`` into the canonical units of ``variable``.

    ``None`` or an empty string means the file states no units: canonical is assumed.

    Raises
    ------
    KeyError
        When the units are stated but not convertible (the caller names the file).
    """
    if units is None or not str(units).strip() or str(units).strip() in {"-", "1"}:
        return 1.0
    canon = VARIABLES[variable].units
    u = str(units).strip().lower().replace("**", "^").replace("^", "")
    u = re.sub(r"\s+", " ", u)
    table = _UNIT_FACTORS[canon]
    # blanks around '/' do not matter ("m / s"); other blanks do: "m m" is not "mm"
    for cand in (u, re.sub(r"\s*/\s*", "/", u)):
        if cand in table:
            return table[cand]
    raise KeyError(f"cannot convert units {units!r} to {canon!r} for {variable}")
