"""Operability and the scatter diagram declared once (:class:`~wxops.weather.analysis.AnalysisSpec`).

The CLI commands (``wxops operability``, ``wxops scatter``), ``Site.operability()`` /
``Site.scatter()`` and ``wxops grid operability`` are built from these (docs/methods.md 4-5).
"""

from __future__ import annotations

from typing import Any

from wxops.weather.analysis import MAX_SECTORS, AnalysisSpec, Param, ParamError
from wxops.weather.choices import (
    BY_CHOICES,
    OPERABILITY_METHODS,
    PERIOD_VARIABLES,
    SCATTER_CELLS,
    SCATTER_VALUES,
)

__all__ = ["OPERABILITY", "SCATTER", "parse_gamma"]

#: smallest scatter bin widths: Hs [m] and period [s] (at most ~3000 x 600 cells over 30 m x 60 s)
HS_STEP_MIN_M, T_STEP_MIN_S = 0.01, 0.1

GAMMA = Param(
    "gamma",
    "text",
    "Spectrum for period conversions: pm (default, Tp = 1.4049 Tz), a JONSWAP gamma, or auto "
    "(the RP-H103 2.2.6.9 default rule).",
    metavar="pm|auto|G",
)
BINS = (
    Param(
        "hs_step",
        "float",
        f"Scatter Hs bin width [m] ({HS_STEP_MIN_M:g} .. 20).",
        default=0.5,
        unit="m",
        lo=HS_STEP_MIN_M,
        hi=20,
        show_default=True,
    ),
    Param(
        "t_step",
        "float",
        f"Scatter period bin width [s] ({T_STEP_MIN_S:g} .. 60).",
        default=1.0,
        unit="s",
        lo=T_STEP_MIN_S,
        hi=60,
        show_default=True,
    ),
)


def parse_gamma(text: str | None) -> float | str | None:
    """``pm``/None -> None (Pierson-Moskowitz), ``auto`` -> the default rule, else a number in
    [1, 7) (RP-H103 2.2.6.8); a :class:`ParamError` naming ``gamma`` otherwise."""
    if text is None or text.lower() in ("pm", "1", "1.0"):
        return None
    if text.lower() == "auto":
        return "auto"
    try:
        g = float(text)
    except ValueError:
        raise ParamError("pm, auto or a number", name="gamma", value=text) from None
    if not 1.0 <= g < 7.0:
        raise ParamError("gamma must be in [1, 7) (RP-H103 2.2.6.8)", name="gamma", value=text)
    return g


def load_limits(items: list[str]) -> list[Any]:
    """Each limit: a limiting-Hs table file, or ``<variable>_max=V`` / ``_min=V`` (e.g. wind)."""
    from pathlib import Path

    from wxops.operability.limits import load_limit_table
    from wxops.operability.operability import parse_limit

    return [
        parse_limit(str(x)) if "=" in str(x) and not Path(str(x)).exists() else load_limit_table(x)
        for x in items
    ]


def operability_params(params: dict[str, Any]) -> dict[str, Any]:
    """The limits loaded (``combine``: also all of them together), gamma parsed; the scatter
    method's parameters refused with the series method."""
    if params["method"] == "series":
        for name in ("cell", "hs_step", "t_step"):
            if params[name] != OPERABILITY.param(name).default:
                raise ParamError(
                    f"{{{name}}} only applies to the scatter method ({{method}} scatter or both)",
                    usage=True,
                )
    items, combine = params.pop("limit"), params.pop("combine")
    if combine and len(items) < 2:
        raise ParamError("{combine} needs two or more {limit}", usage=True)
    tables = load_limits(items)
    params["limits"] = tables + ([tables] if combine and len(tables) > 1 else [])
    params["gamma"] = parse_gamma(params["gamma"])
    return params


OPERABILITY = AnalysisSpec(
    name="operability",
    title="operability for limiting-Hs tables (docs/methods.md 5)",
    params=(
        Param(
            "limit",
            "texts",
            "Limiting-Hs table (CSV/TOML), or a limit on one variable such as "
            "wind_speed_max=15 (x < 15) or tp_min=5 (x >= 5); repeatable, each is one criterion.",
            default=(),
            required=True,
            flag="--limit",
            metavar="FILE|VAR_max=V",
        ),
        Param("combine", "flag", "Also report all limits together (most restrictive).", False),
        Param(
            "by",
            "choice",
            "Per calendar month, season or year (plus 'all'), or the record only.",
            default="month",
            choices=BY_CHOICES,
            show_default=True,
        ),
        Param(
            "method",
            "choice",
            "From the time series, from the scatter diagram, or both side by side.",
            default="both",
            choices=OPERABILITY_METHODS,
            show_default=True,
        ),
        Param(
            "cell",
            "choice",
            "Scatter cell convention: centre below the curve, or whole cell below it.",
            default="centre",
            choices=SCATTER_CELLS,
            show_default=True,
        ),
        *BINS,
        Param(
            "heading_deg",
            "float",
            "Vessel heading [deg from N] for directional tables (relative = wave_dir - heading).",
            unit="deg",
            lo=-360,
            hi=360,
            flag="--heading",
        ),
        GAMMA,
    ),
    kernel="wxops.operability.operability:operability",
    keys=("limit", "method", "period"),
    main="operability",
    plots={"bars": "wxops.api.plots:_operability_plot"},
    prepare="wxops.operability.analyses:operability_params",
)


def scatter_params(params: dict[str, Any]) -> dict[str, Any]:
    """Limit curves loaded, gamma parsed; a heading only with sectors."""
    if params["heading_deg"] is not None and not params["sectors"]:
        raise ParamError("{heading_deg} only applies with {sectors}", usage=True)
    from wxops.operability.limits import load_limit_table

    params["limits"] = [load_limit_table(f) for f in params.pop("limit")]
    params["gamma"] = parse_gamma(params["gamma"])
    return params


SCATTER = AnalysisSpec(
    name="scatter",
    title="scatter diagram of Hs against Tz or Tp (RP-H103 8.3, docs/methods.md 4)",
    params=(
        Param(
            "period",
            "choice",
            "Period axis [default: tz if the series has it, else tp].",
            choices=PERIOD_VARIABLES,
        ),
        Param(
            "by",
            "choice",
            "One diagram for the record, per calendar month, season or year.",
            default="all",
            choices=BY_CHOICES,
            show_default=True,
        ),
        *BINS,
        Param(
            "sectors",
            "int",
            f"Split by N (1 .. {MAX_SECTORS}) wave-direction sectors (sector 0 centred on N; a "
            "sector_deg column, probabilities joint over the sectors).",
            lo=1,
            hi=MAX_SECTORS,
        ),
        Param(
            "heading_deg",
            "float",
            "With --sectors: directions relative to this vessel heading [deg from N] "
            "(0 = head seas).",
            unit="deg",
            lo=-360,
            hi=360,
            flag="--heading",
        ),
        Param(
            "values",
            "choice",
            "Table cells: counts, probabilities or parts per thousand.",
            default="counts",
            choices=SCATTER_VALUES,
            show_default=True,
        ),
        Param(
            "limit",
            "texts",
            "Limiting-Hs table to draw as a curve (repeatable).",
            default=(),
            flag="--limit",
        ),
        GAMMA,
    ),
    kernel="wxops.operability.scatter_summary:scatter_report",
    keys=("hs_bin",),
    main="counts",
    prepare="wxops.operability.analyses:scatter_params",
)
