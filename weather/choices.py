"""Choice lists shared by the library, the command line and the configuration files, defined once.

This module imports nothing heavy: the CLI builds its ``click.Choice`` options from these tuples
without loading pandas, numpy or scipy, so ``wxops --help`` stays fast. The modules that
implement each choice import their tuple from here (``wxops.weather.store.KINDS`` and the
others are the same objects).
"""

from __future__ import annotations

__all__ = [
    "KINDS",
    "OBSERVED_KINDS",
    "MODES",
    "BY_CHOICES",
    "WEIBULL_METHODS",
    "EXTREMES_METHODS",
    "PERIOD_VARIABLES",
    "SIMULATION_BY",
    "GONOGO_RULES",
    "TRUTH_KINDS",
    "SCATTER_BY",
    "TABLE_BY",
    "HTML_FIGURES",
]

#: dataset kinds the store knows
KINDS: tuple[str, ...] = ("hindcast", "measured", "nrt", "forecast")
#: kinds a plain ``series(site)`` chooses among (forecasts and NRT are asked for by name)
OBSERVED_KINDS: tuple[str, ...] = ("hindcast", "measured")
#: how an event's duration is counted: whole samples, or interpolated crossings (docs/methods.md 3)
MODES: tuple[str, ...] = ("samples", "interpolate")
#: how a record is split into periods (``--by``)
BY_CHOICES: tuple[str, ...] = ("all", "month", "season", "year")
#: how the Weibull distribution of event durations is fitted (``--weibull``)
WEIBULL_METHODS: tuple[str, ...] = ("mle", "lsq", "censored")
#: how return values are fitted (``wxops extremes --method``, ``[climate] method``)
EXTREMES_METHODS: tuple[str, ...] = ("pot", "gev", "weibull3")
#: the period variable of a scatter diagram and of a limiting-Hs table (``[scatter] period``)
PERIOD_VARIABLES: tuple[str, ...] = ("tz", "tp")
#: how simulated starts are grouped (``wxops simulate --by``, ``[campaign] by``)
SIMULATION_BY: tuple[str, ...] = ("month", "week", "all")
#: the go/no-go decision rules of an operation (``rule``, ``[verify] rule``)
GONOGO_RULES: tuple[str, ...] = ("ensemble", "alpha", "both")
#: dataset kinds that can say what happened (``wxops verify --truth-kind``, ``[verify] truth_kind``)
TRUTH_KINDS: tuple[str, ...] = ("hindcast", "measured", "nrt")
#: periods of the operability bars of a scatter report section (``[scatter] by``)
SCATTER_BY: tuple[str, ...] = ("month", "all")
#: periods of one table per period (``[scatter] table_8_1_by``): the record, months or seasons
TABLE_BY: tuple[str, ...] = ("all", "month", "season")
#: how the HTML report embeds its figures: the PDF's raster as PNG, or inline vector SVG
HTML_FIGURES: tuple[str, ...] = ("png", "svg")
