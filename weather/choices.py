"""Choice lists shared by the library, the command line and the configuration files, defined once.

This module imports nothing heavy: the CLI builds its ``click.Choice`` options from these tuples
without loading pandas, numpy or scipy, so ``wxops --help`` stays fast. The modules that
implement each choice import their tuple from here (``wxops.weather.store.KINDS`` and the
others are the same objects).
"""

from __future__ import annotations

from wxops.weather.errors import InputError

__all__ = [
    "check_choice",
    "START_WORDS",
    "KINDS",
    "DATASET_KINDS",
    "OBSERVED_KINDS",
    "MODES",
    "BY_CHOICES",
    "WEIBULL_METHODS",
    "EXTREMES_METHODS",
    "PERIOD_VARIABLES",
    "CONTOUR_MARGINALS",
    "SIMULATION_BY",
    "GONOGO_RULES",
    "NRT_ACTIONS",
    "TRUTH_KINDS",
    "SCATTER_BY",
    "SEASONAL_BY",
    "HTML_FIGURES",
    "ANNUAL_METHODS",
    "GAP_RULES",
    "ON_EXCEED",
    "ON_CONFLICT",
    "OPERABILITY_METHODS",
    "OPERABILITY_FORMS",
    "SCATTER_CELLS",
    "SCATTER_VALUES",
    "RESPONSE_STATISTICS",
    "RAO_CONVENTIONS",
    "RESPONSE_CONVERSIONS",
    "EXCEEDANCE_BY",
    "CALENDAR_BY",
    "CAMPAIGN_BY",
    "RANK_BY",
    "TIDE_VARIABLES",
    "SYNTH_RESIDUALS",
    "SYNTH_GROUPS",
]

#: dataset kinds a file is ingested as
KINDS: tuple[str, ...] = ("hindcast", "measured", "nrt", "forecast")
#: every dataset kind the store holds: those ingested and those wxops derives itself
#: (``synthetic``: ``wxops synth run``, docs/methods.md 14)
DATASET_KINDS: tuple[str, ...] = (*KINDS, "synthetic")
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
#: the Hs marginal of the contours' joint model (``wxops contours --marginal``, docs/methods.md 10)
CONTOUR_MARGINALS: tuple[str, ...] = ("weibull", "tail")
#: how simulated starts are grouped (``wxops simulate --by``, ``[campaign] by``)
SIMULATION_BY: tuple[str, ...] = ("month", "week", "all")
#: the go/no-go decision rules of an operation (``rule``, ``[verify] rule``)
GONOGO_RULES: tuple[str, ...] = ("ensemble", "alpha", "both")
#: what a near-real-time reading beyond its margin does to a go decision (``[nrt] action``)
NRT_ACTIONS: tuple[str, ...] = ("flag", "no-go")
#: dataset kinds that can say what happened (``wxops verify --truth-kind``, ``[verify] truth_kind``)
TRUTH_KINDS: tuple[str, ...] = ("hindcast", "measured", "nrt")
#: periods of the operability bars of a scatter report section (``[scatter] by``)
SCATTER_BY: tuple[str, ...] = ("month", "all")
#: periods that recur every year: the record, calendar months or seasons (``wxops extremes --by``,
#: ``[scatter] table_8_1_by``)
SEASONAL_BY: tuple[str, ...] = ("all", "month", "season")
#: how the HTML report embeds its figures: the PDF's raster as PNG, or inline vector SVG
HTML_FIGURES: tuple[str, ...] = ("png", "svg")
#: the year's return value: derived from the seasons/months/sectors, or fitted on its own
#: (``wxops extremes --annual``)
ANNUAL_METHODS: tuple[str, ...] = ("derived", "fit")
#: what a gap longer than the filling limit means to a simulated start (``--gaps``, docs/methods.md 6)
GAP_RULES: tuple[str, ...] = ("censor", "unworkable")
#: a stored time given other values by a new ingest: fail, take the new, keep the old
#: (``wxops ingest --on-conflict``)
ON_CONFLICT: tuple[str, ...] = ("error", "replace", "keep")
#: how operability is computed: from the time series, from the scatter diagram, or both
#: (``wxops operability --method``)
OPERABILITY_METHODS: tuple[str, ...] = ("series", "scatter", "both")
#: the operability table's layout: long, or the RP-H103 Table 8-2 form (``--form``)
OPERABILITY_FORMS: tuple[str, ...] = ("long", "8-2")
#: which scatter cells count as operable: centre below the curve, or the whole cell (``--cell``)
SCATTER_CELLS: tuple[str, ...] = ("centre", "conservative")
#: what a scatter table's cells hold (``wxops scatter --values``)
SCATTER_VALUES: tuple[str, ...] = ("counts", "probability", "ppt")
#: the response statistic a limiting-Hs table is derived for (``wxops limits from-rao --statistic``)
RESPONSE_STATISTICS: tuple[str, ...] = ("significant", "mpm", "std")
#: how an RAO file's headings are measured (``--rao-convention``)
RAO_CONVENTIONS: tuple[str, ...] = ("wxops", "wamit")
#: how a response table's amplitudes are converted before the limit applies (``--convert``)
RESPONSE_CONVERSIONS: tuple[str, ...] = ("significant-to-mpm",)
#: periods of the hours-below-threshold table (``wxops climate hours-below --by``)
EXCEEDANCE_BY: tuple[str, ...] = ("year", "month")
#: the calendar unit of window-start probabilities (``wxops climate window-starts --by``)
CALENDAR_BY: tuple[str, ...] = ("day", "week")
#: the start periods a campaign ranks (``wxops campaign --by``)
CAMPAIGN_BY: tuple[str, ...] = ("week", "month")
#: what a campaign ranks its start periods by (``wxops campaign --rank-by``; cost from fleet files)
RANK_BY: tuple[str, ...] = ("p50", "p90", "cost_p50", "cost_p90")

#: what an exceedance after a GO does (``--on-exceed``, docs/methods.md 13)
ON_EXCEED: tuple[str, ...] = ("abort", "continue")


def check_choice(what: str, value: object, choices: tuple[str, ...]) -> str:
    """``value`` when it is one of ``choices``, else an InputError naming ``what`` and the choices.

    The one wording of a bad choice given to the library: ``--by 'x': choose one of week,
    month`` (``what`` is the option or argument name as the user wrote it).
    """
    if value not in choices:
        raise InputError(f"{what} {value!r}: choose one of {', '.join(choices)}")
    return str(value)


#: the named start rules of a campaign (``[campaign] starts``; a list of dates is the other form):
#: ``daily`` 00:00 UTC each day, ``hourly`` each hour (a record with another step is refused:
#: use ``step``), ``step`` every step of the record
START_WORDS: tuple[str, ...] = ("daily", "hourly", "step")
#: the variables a tidal fit takes (``wxops tide fit --variable``, docs/tides.md)
TIDE_VARIABLES: tuple[str, ...] = ("water_level", "current_speed")

#: how a synthetic record draws its VAR innovations (``wxops synth run --residuals``,
#: docs/methods.md 14)
SYNTH_RESIDUALS: tuple[str, ...] = ("gaussian", "resample")
#: the groups of statistics of the synthetic-record check (``wxops synth check``)
SYNTH_GROUPS: tuple[str, ...] = ("marginals", "persistence", "windows", "correlations", "extremes")
