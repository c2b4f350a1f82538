"""The weather statistics declared once (:class:`~wxops.weather.analysis.AnalysisSpec`).

Each spec names its kernel; the CLI command, ``Site.<name>()``, the grid analysis and the
report section are built from it (docs/methods.md gives each section). The parameters several
statistics share (the criteria, the periods, the gap fill) are declared here once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from wxops.weather.analysis import (
    HS_MAX_M,
    MAX_BOOT,
    MAX_HOURS,
    MAX_RETURN_PERIOD_Y,
    MAX_SECTORS,
    AnalysisSpec,
    Param,
    ParamError,
)
from wxops.weather.choices import (
    ANNUAL_METHODS,
    BY_CHOICES,
    CALENDAR_BY,
    CONTOUR_MARGINALS,
    EXCEEDANCE_BY,
    EXTREMES_METHODS,
    MODES,
    PERIOD_VARIABLES,
    SEASONAL_BY,
    WEIBULL_METHODS,
)

__all__ = [
    "CONTOURS",
    "DESIGN",
    "EXTREMES",
    "HOURS_BELOW",
    "MAX_GAP",
    "PERSISTENCE",
    "SPLICE",
    "STATISTICS",
    "WINDOWS",
    "WINDOW_STARTS",
    "criteria_params",
    "period_params",
]

_GRID_T_PRIME = (
    "the RP-H103 8.5.2.5-6 functions at t' are a second table per criterion and "
    "period, not a value per point; run `wxops persistence SITE --t-prime` at a point"
)


def criteria_params(hs_help: str, example: str) -> tuple[Param, Param]:
    """``hs`` (Hs thresholds [m]: the criteria ``hs < H``) and ``criterion`` (texts)."""
    return (
        Param(
            "hs",
            "floats",
            hs_help,
            unit="m",
            lo=0,
            hi=HS_MAX_M,
            lo_open=True,
            metavar="H1,H2,...",
        ),
        Param(
            "criterion",
            "texts",
            f"A criterion, e.g. '{example}' (repeatable).",
            default=(),
            metavar="EXPR",
        ),
    )


def period_params(default: str = "all") -> tuple[Param, Param]:
    """``by`` (periods; ``default``) and ``seasons`` (``NAME=Mon-Mon`` for ``by = season``)."""
    return (
        Param(
            "by",
            "choice",
            "Periods: the whole record, calendar months, seasons or years.",
            default=default,
            choices=BY_CHOICES,
            show_default=True,
        ),
        Param(
            "seasons",
            "texts",
            "A season for --by season, e.g. --season summer=Apr-Sep "
            "(repeatable; default DJF, MAM, JJA, SON).",
            default=(),
            flag="--season",
            metavar="NAME=Mon-Mon",
        ),
    )


#: the variable an analysis of one variable reads (canonical name)
VARIABLE = Param("variable", "text", "Canonical variable.", default="hs", show_default=True)

MAX_GAP = Param(
    "max_gap_h",
    "float",
    "Fill gaps up to this many hours by linear interpolation [h] (docs/methods.md 1.3).",
    default=6.0,
    unit="h",
    lo=0,
    hi=MAX_HOURS,
    aliases=("--max-gap",),
    show_default=True,
)

#: the bounds of a return period [years] and of the bootstrap resamples, as parameters share them
RETURN_PERIODS: dict[str, Any] = dict(unit="years", lo=0, hi=MAX_RETURN_PERIOD_Y, lo_open=True)
N_BOOT: dict[str, Any] = dict(lo=0, hi=MAX_BOOT, show_default=True)


#: the bootstrap interval's level and seed (extremes, design)
INTERVAL = (
    Param(
        "ci",
        "float",
        "Confidence level.",
        default=0.90,
        lo=0,
        hi=1,
        lo_open=True,
        hi_open=True,
        show_default=True,
    ),
    Param(
        "seed",
        "int",
        "Seed of the bootstrap's random numbers (the same seed, the same interval).",
        default=0,
        lo=0,
        hi=2**32 - 1,
        show_default=True,
    ),
)


def criteria(params: dict[str, Any]) -> dict[str, Any]:
    """``hs`` / ``criterion`` -> ``criteria`` (exactly one of them), then :func:`periods`."""
    from wxops.weather.criteria import hs_criteria

    hs, criterion = params.pop("hs"), params.pop("criterion")
    if hs is not None and criterion:
        raise ParamError("give either {hs} or {criterion}, not both", usage=True)
    if hs is None and not criterion:
        raise ParamError(
            "give {hs} 1,1.5,2 or {criterion} 'hs < 2 and wind_speed < 15'", usage=True
        )
    params["criteria"] = hs_criteria(hs) if hs is not None else list(criterion)
    return periods(params)


def periods(params: dict[str, Any]) -> dict[str, Any]:
    """``seasons`` only with ``by = season`` (an empty list is None: the default seasons)."""
    seasons = list(params.get("seasons") or ())
    if seasons and params.get("by") != "season":
        raise ParamError("{seasons} only applies with {by} season", usage=True)
    params["seasons"] = seasons or None
    return params


WINDOWS = AnalysisSpec(
    name="windows",
    title="weather windows (docs/methods.md 2.5)",
    params=(
        *criteria_params(
            "Hs limits [m]: the criteria hs < H, e.g. --hs 1,1.5,2,2.5.",
            "hs < 2 and wind_speed < 12",
        ),
        Param(
            "durations_h",
            "floats",
            "Window lengths [h], e.g. --durations 6,12,24,48.",
            default=(12.0, 24.0, 48.0),
            show_default=True,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            flag="--durations",
            metavar="D1,D2,...",
        ),
        *period_params(),
        MAX_GAP,
    ),
    kernel="wxops.weather.windows:window_table",
    keys=("criterion", "duration_h", "period"),
    main="wait_mean_h",
    plots={"heatmap": "wxops.api.plots:_heatmap_plot"},
    prepare="wxops.weather.analyses:criteria",
)


def persistence_kernel(frame: Any, **params: Any) -> Any:
    """:func:`~wxops.weather.persistence.persistence_table` in its flat form (the CSV's
    columns: Weibull fits as ``wc_*`` / ``ws_*``), the table of every face but the JSON's."""
    from wxops.weather.persistence import persistence_table, tidy

    return tidy(persistence_table(frame, **params)).drop(
        columns=["duration_functions"], errors="ignore"
    )


PERSISTENCE = AnalysisSpec(
    name="persistence",
    title="persistence of calm and storm periods (RP-H103 8.5.2, docs/methods.md 2)",
    params=(
        *criteria_params(
            "Hs thresholds [m]: calm is hs < H (RP-H103 8.2.2), e.g. --hs 1,1.5,2.",
            "hs < 2.5 and wind_speed < 15 and 6 <= tp <= 12",
        ),
        *period_params(),
        Param(
            "mode",
            "choice",
            "Durations as n samples x dt, or between interpolated crossing times.",
            default="samples",
            choices=MODES,
            show_default=True,
        ),
        MAX_GAP,
        Param(
            "weibull",
            "choice",
            "Weibull fit of durations: MLE (loc 0), least squares on "
            "the Weibull plot, or right-censored MLE.",
            default="mle",
            choices=WEIBULL_METHODS,
            show_default=True,
        ),
        Param(
            "t_prime_h",
            "floats",
            "Also give the RP-H103 8.5.2.5-6 functions at t' [h], fitted and empirical "
            "side by side (a second table; --view functions for CSV).",
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            flag="--t-prime",
            metavar="T1,T2,...",
            grid=_GRID_T_PRIME,
        ),
    ),
    kernel="wxops.weather.analyses:persistence_kernel",
    keys=("criterion", "period"),
    main="tau_c_h",
    plots={"threshold": "wxops.api.plots:_threshold_plot"},
    prepare="wxops.weather.analyses:criteria",
)


def hours_below_kernel(
    frame: Any, *, variable: str, thresholds: list[float], by: str, per_year: bool
) -> Any:
    """:func:`~wxops.weather.climate_tables.hours_below` per year (``per_year``) or its spread
    across years (:func:`~wxops.weather.climate_tables.hours_below_summary`)."""
    from wxops.weather.climate_tables import hours_below, hours_below_summary

    table = hours_below(frame, variable, thresholds, by=by)
    return table if per_year else hours_below_summary(table)


HOURS_BELOW = AnalysisSpec(
    name="hours_below",
    title="hours below thresholds per year or month (docs/methods.md 2.5, 3)",
    params=(
        VARIABLE,
        Param(
            "thresholds",
            "floats",
            "Thresholds (units of the variable): hours with x < X.",
            default=(0.5, 1, 1.5, 2, 2.5, 3, 4, 5),
            show_default=True,
            metavar="X1,X2,...",
        ),
        Param(
            "by",
            "choice",
            "Per calendar year, or per year and month.",
            default="month",
            choices=EXCEEDANCE_BY,
            show_default=True,
        ),
        Param(
            "per_year",
            "flag",
            "Every year (or year-month) as its own row instead of the spread across years.",
            default=False,
        ),
    ),
    kernel="wxops.weather.analyses:hours_below_kernel",
    keys=("threshold", "month"),  # by year: threshold; per_year adds the year
    main="hours_p50_h",
)

WINDOW_STARTS = AnalysisSpec(
    name="window_starts",
    title="probability that a weather window starts on each day or week of the year "
    "(docs/methods.md 2.5)",
    params=(
        Param(
            "criterion",
            "text",
            "The window's criterion, e.g. 'hs < 2' or 'hs < 2 and wind_speed < 12'.",
            required=True,
            metavar="EXPR",
        ),
        Param(
            "duration_h",
            "float",
            "Window length [h].",
            required=True,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            flag="--duration",
        ),
        Param(
            "by",
            "choice",
            "Day of year (1-366) or 7-day week of the year (1-53).",
            default="week",
            choices=CALENDAR_BY,
            show_default=True,
        ),
        MAX_GAP,
    ),
    kernel="wxops.weather.climate_tables:window_start_probability",
    keys=("week",),  # by day: day
    main="p_start",
)


EXTREMES = AnalysisSpec(
    name="extremes",
    title="return values for the year and per season, month or sector (docs/methods.md 3, 10)",
    params=(
        VARIABLE,
        Param(
            "by",
            "choice",
            "Periods: the year, calendar months or seasons.",
            default="all",
            choices=SEASONAL_BY,
            show_default=True,
        ),
        period_params()[1],  # the seasons of --by season
        Param(
            "sectors",
            "int",
            "Directional extremes in N equal sectors (e.g. 8), sector 0 centred on "
            "north; the year is derived from the sectors.",
            lo=1,
            hi=MAX_SECTORS,
            metavar="N",
        ),
        Param(
            "direction",
            "text",
            "Direction column for --sectors [default: wave_dir for hs, wind_dir for wind_speed].",
            metavar="VARIABLE",
        ),
        Param(
            "method",
            "choice",
            "pot: peaks over threshold, GPD; gev: annual (season-year) maxima, GEV; "
            "weibull3: 3-parameter Weibull of all sea states (DNV-RP-C205).",
            default="pot",
            choices=EXTREMES_METHODS,
            show_default=True,
        ),
        Param(
            "annual",
            "choice",
            "The year's value: derived from the seasons/months/sectors (F_year = prod "
            "F), or fitted on its own with any x_T(year) < x_T(season) flagged.",
            default="derived",
            choices=ANNUAL_METHODS,
            show_default=True,
        ),
        Param(
            "return_periods",
            "floats",
            "Return periods [years].",
            default=(1, 3, 5, 10, 25),
            metavar="T1,T2,...",
            **RETURN_PERIODS,
            show_default=True,
        ),
        Param(
            "threshold_quantile",
            "float",
            "POT threshold as a quantile of each period's values [default: 0.99 for "
            "the year; for a season or month 1 - 0.01/(its fraction of the year), "
            "e.g. 0.96 and 0.88: the same exceedance time per year].",
            lo=0,
            hi=1,
            lo_open=True,
            hi_open=True,
        ),
        Param(
            "min_separation_h",
            "float",
            "Declustering: storms closer than this are one [h].",
            default=48.0,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            flag="--separation",
            show_default=True,
        ),
        Param(
            "sea_state_h",
            "float",
            "Sea-state duration for --method weibull3 [h].",
            default=3.0,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            show_default=True,
        ),
        Param(
            "n_boot",
            "int",
            f"Bootstrap resamples for the confidence interval (0 .. {MAX_BOOT}).",
            default=200,
            lo=0,
            hi=MAX_BOOT,
            show_default=True,
        ),
        *INTERVAL,
        Param(
            "populations",
            "text",
            "An event list (CSV: start,end,type, e.g. tropical / extratropical storms): each "
            "population fitted apart, the steps outside every event as 'other', the year "
            "derived from them (F = prod F_i) as from seasons. With --by all.",
            metavar="FILE",
        ),
        Param(
            "diagnostics",
            "flag",
            "Also the threshold diagnostics: mean residual life and GPD parameter "
            "stability over thresholds q0.90-q0.995.",
            default=False,
        ),
    ),
    kernel="wxops.weather.extremes.analysis:fit_extremes",
    keys=("period", "return_period_y"),
    main="value",
    plots={
        "return_levels": "wxops.api.plots:_return_level_plot",
        "fit": "wxops.api.plots:_fit_plot",
        "diagnostics": "wxops.api.plots:_diagnostics_plot",
    },
    prepare="wxops.weather.analyses:periods",
)


@dataclass(frozen=True)
class ContourAnalysis:
    """IFORM contours with their checks: ``model`` (the joint model), ``contours`` (return
    period [years] -> the points' frame), ``checks`` (against the extremes and the record)."""

    model: Any
    contours: dict[float, Any]
    checks: Any

    def table(self) -> Any:
        """One row per point: ``return_period_y``, ``hs`` [m], ``tz`` or ``tp`` [s]."""
        import pandas as pd

        p = self.model.period
        parts = [c.assign(return_period_y=t) for t, c in self.contours.items()]
        return pd.concat(parts, ignore_index=True)[["return_period_y", "hs", p]]


def contours_kernel(
    frame: Any,
    *,
    return_periods: list[float],
    period: str | None,
    sea_state_h: float,
    n_points: int,
    marginal: str,
    tail_quantile: float,
    n_boot: int,
) -> ContourAnalysis:
    """The joint model fitted, a contour per return period, the checks against the extremes."""
    from wxops.weather.longterm import contour_checks, fit_joint_model, iform_contour

    model = fit_joint_model(frame, period=period, marginal=marginal, tail_quantile=tail_quantile)
    contours = {
        t: iform_contour(model, t, sea_state_h=sea_state_h, n_points=n_points)
        for t in return_periods
    }
    checks = contour_checks(frame, model, return_periods, sea_state_h=sea_state_h, n_boot=n_boot)
    return ContourAnalysis(model, contours, checks)


CONTOURS = AnalysisSpec(
    name="contours",
    title="IFORM environmental contours of the DNV-RP-C205 joint model (docs/methods.md 10)",
    params=(
        Param(
            "return_periods",
            "floats",
            "Return periods [years].",
            default=(1, 10, 100),
            metavar="T1,T2,...",
            show_default=True,
            **RETURN_PERIODS,
        ),
        Param(
            "period",
            "choice",
            "Wave period of the joint model [default: tz when the series has it, else tp].",
            choices=PERIOD_VARIABLES,
        ),
        Param(
            "sea_state_h",
            "float",
            "Sea-state duration [h]: the exceedance probability per sea state is "
            "d / (T 365.25 24).",
            default=3.0,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            show_default=True,
        ),
        Param(
            "n_points",
            "int",
            "Points on each contour.",
            default=180,
            lo=8,
            hi=3600,
            show_default=True,
        ),
        Param(
            "marginal",
            "choice",
            "Hs marginal: the Weibull-3P of all sea states (C205), or 'tail': above the "
            "--tail-quantile threshold the GPD of all sea states above it (continuous at it).",
            default="weibull",
            choices=CONTOUR_MARGINALS,
            show_default=True,
        ),
        Param(
            "tail_quantile",
            "float",
            "Threshold of --marginal tail, as a quantile of the sea states' Hs.",
            default=0.99,
            lo=0.5,
            hi=1,
            hi_open=True,
            show_default=True,
        ),
        Param(
            "n_boot",
            "int",
            "Bootstrap resamples of the POT/GPD interval the contours are checked against.",
            default=200,
            **N_BOOT,
        ),
    ),
    kernel="wxops.weather.analyses:contours_kernel",
    keys=("return_period_y",),
    main="hs",
    plots={"contours": "wxops.api.plots:_contour_plot"},
)

DESIGN = AnalysisSpec(
    name="design",
    title="design sea state of a weather-unrestricted operation (RP-H103 8.5.1.1, 4.3.2.1)",
    params=(
        Param(
            "t_r_h",
            "float",
            "Reference period T_R of the operation [h] (planned duration + contingency).",
            required=True,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            flag="--t-r",
        ),
        Param(
            "months",
            "text",
            "The months the operation may run in, e.g. Jun-Aug (may wrap: Nov-Feb).",
            default="Jan-Dec",
            metavar="Mon-Mon",
            show_default=True,
        ),
        Param(
            "return_period_y",
            "float",
            "Return period [years] per the governing standard (the user's choice; wxops "
            "holds no standard's table).",
            required=True,
            flag="--return-period",
            **RETURN_PERIODS,
        ),
        Param(
            "method",
            "choice",
            "Extreme-value method (see wxops extremes --help).",
            default="pot",
            choices=EXTREMES_METHODS,
            show_default=True,
        ),
        Param(
            "n_boot",
            "int",
            "Bootstrap resamples for the confidence interval.",
            default=200,
            **N_BOOT,
        ),
        *INTERVAL,
    ),
    kernel="wxops.weather.longterm:design_criteria",
    keys=(),
    main="hs_design_m",
    plots={"fit": "wxops.api.plots:_design_plot"},
)


STATISTICS = AnalysisSpec(
    name="statistics",
    title="statistics of a variable per period: mean, spread, quantiles (docs/methods.md 1.5)",
    params=(
        VARIABLE,
        *period_params("month"),
        Param(
            "quantiles",
            "floats",
            "Quantiles (probabilities in (0, 1)), each a column p<percent>.",
            default=(0.1, 0.5, 0.9, 0.99),
            lo=0,
            hi=1,
            lo_open=True,
            hi_open=True,
            metavar="Q1,Q2,...",
            show_default=True,
        ),
    ),
    kernel="wxops.weather.statistics:variable_statistics",
    keys=("period",),
    main="mean",
    prepare="wxops.weather.analyses:periods",
    help="""Statistics of one variable per period: n, mean, std, min, quantiles, max (docs/methods.md 1.5).

    \b
    Examples:
      wxops statistics field
      wxops statistics field --variable wind_speed --by season --format json
      wxops statistics field --by year --quantiles 0.5,0.9,0.99

    Missing steps are left out (n_values counts the steps with data); no gap is filled.
    """,
    generic=True,
    grid=True,
)


def splice_params(params: dict[str, Any]) -> dict[str, Any]:
    """``variables``: the comma-separated names as a list (None: every variable of the primary);
    a dataset completed from itself refused in the face's words."""
    if params["primary"] == params["fill"]:
        raise ParamError(f"{{primary}} and {{fill}} are the same dataset {params['fill']!r}")
    text = params["variables"]
    params["variables"] = [v.strip() for v in text.split(",") if v.strip()] if text else None
    return params


SPLICE = AnalysisSpec(
    name="splice",
    title="a measured series completed from a hindcast of the same site, stored as a new "
    "dataset (docs/methods.md 6)",
    params=(
        Param(
            "primary",
            "text",
            "The dataset to complete (e.g. the measured one); its grid and span are kept.",
            required=True,
        ),
        Param(
            "fill",
            "text",
            "The dataset its missing values come from (a hindcast of the same site).",
            required=True,
        ),
        Param("name", "text", "Name of the new, derived dataset.", required=True, flag="--as"),
        Param("variables", "text", "Comma-separated variables [default: all of the primary's]."),
    ),
    # called with the writable store and the site: splice(store, site, **params)
    kernel="wxops.weather.splice:splice",
    keys=("variable",),
    main="n_fill",
    prepare="wxops.weather.analyses:splice_params",
)
