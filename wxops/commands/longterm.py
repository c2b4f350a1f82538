"""Long-term commands: ``contours``, ``design`` and the planner tables under ``climate``.

docs/methods.md 10 and 2.5; RP-H103 8.5.1.1, 4.3.2.1; DNV-RP-C205 3.6.3. Each command
reads the site's series, calls one library function and prints with
:func:`wxops.output.emit`.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import click

from wxops.commands.series import _load, _series_options
from wxops.context import AppContext, pass_app
from wxops.options import spec_options, spec_params
from wxops.output import emit, format_option, snap_zeros
from wxops.weather.analyses import CONTOURS, DESIGN, HOURS_BELOW, WINDOW_STARTS
from wxops.weather.errors import WxopsWarning

if TYPE_CHECKING:  # pandas and numpy load inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = ["COMMANDS", "climate", "contours", "design"]


@click.command()
@click.argument("site")
@spec_options(CONTOURS)
@click.option(
    "--scatter",
    is_flag=True,
    help="Also the scatter diagram generated from the model beside the record's own "
    "(0.5 m x 1 s, probabilities).",
)
@_series_options
@format_option
@pass_app
def contours(app: AppContext, site: str, scatter, kind, dataset, start, end, fmt, **values) -> None:
    """IFORM environmental contours of Hs and Tz (or Tp) from the DNV-RP-C205 joint model (docs/methods.md 10).

    \b
    Examples:
      wxops contours field --return-periods 1,10,100
      wxops contours field --marginal tail
      wxops contours field --period tp --format json
      wxops contours field --return-periods 50 --sea-state-h 1 --format csv
      wxops contours field --scatter

    Joint model: 3-parameter Weibull Hs (maximum likelihood), or with --marginal tail its
    tail-consistent form (GPD above the 0.99 quantile); log-normal T | Hs with
    mu = a0 + a1 Hs^a2 and sigma = b0 + b1 exp(b2 Hs) fitted to 0.5 m Hs bins.
    Beside each contour: the marginal's N-year Hs, the POT/GPD estimate of the same N (the
    year fitted on its own) with its interval, the record maximum and the sea states outside
    it; a warning when the marginal is below the interval or more sea states lie outside
    than expected (any, for N at least the record's years).
    JSON: {"model": ..., "checks": [...], "warnings": [...],
    "contours": [{"return_period_y", "points": [{"hs", "tz"}]}]}.
    """
    import pandas as pd

    params, kernel = spec_params(CONTOURS, values)
    sea_state_h = params["sea_state_h"]
    df = _load(app, site, kind, dataset, start, end)
    res = CONTOURS.run(df, **kernel)
    model, chk = res.model, res.checks
    p = model.period
    cs = list(res.contours.items())
    sc = _scatter_pair(df, model) if scatter else None
    for w in chk.warnings:
        click.echo(f"warning: {w}", err=True)
    checks = chk.table.set_index("return_period_y").to_dict(orient="index")
    if fmt == "json":
        out = {
            "model": model.as_dict() | {"sea_state_h": sea_state_h},
            "checks": chk.table.to_dict(orient="records"),
            "pot_method": chk.pot_method,
            "ci": chk.ci,
            "record_years": chk.record_years,
            "warnings": chk.warnings,
            "contours": [
                {"return_period_y": T, "points": c.to_dict(orient="records")} for T, c in cs
            ],
        }
        if sc is not None:
            out["scatter"] = {"model": sc[0], "record": sc[1]}
        emit(out, fmt)
        return
    if fmt == "csv":
        cols = ["hs_marginal_m", "pot_hs_m", "pot_ci_low_m", "pot_ci_high_m", "record_max_m"]
        parts: list[pd.DataFrame] = []
        for T, c in cs:
            extra = {col: checks[T][col] for col in cols}
            parts.append(c.assign(return_period_y=T, **extra)[["return_period_y", "hs", p, *cols]])
        emit(pd.concat(parts, ignore_index=True), fmt)
        return
    rows = []
    for T, c in cs:
        i = int(c["hs"].idxmax())
        k = checks[T]
        rows.append(
            {
                "return_period_y": T,
                "hs_max_m": c["hs"].iloc[i],
                f"{p}_at_hs_max_s": c[p].iloc[i],
                f"{p}_min_s": c[p].min(),
                f"{p}_max_s": c[p].max(),
                **{c: k[c] for c in ("pot_hs_m", "pot_ci_low_m", "pot_ci_high_m", "record_max_m")},
                "n_outside": int(k["n_outside"]),
                "n_points": len(c),
            }
        )
    m = model
    # sigma's b0 often ends at its bound 0 (1.58e-21 on NDBC 44007): noise beside b1 prints 0
    b0, b1 = snap_zeros([float(m.sigma[0]), float(m.sigma[1])])
    emit(
        pd.DataFrame(rows),
        fmt,
        title=(
            f"{site}: IFORM contours, {sea_state_h:g}-h sea states; joint model (DNV-RP-C205 3.6.3) "
            f"from {m.n} sea states: {m.describe_marginal()}; ln {p} | Hs: mu = {m.mu[0]:.3f} + "
            f"{m.mu[1]:.3f} Hs^{m.mu[2]:.3f}, sigma = {b0:.3g} + {b1:.3f} "
            f"exp({m.sigma[2]:.3f} Hs); hs_max_m is the marginal's N-year Hs, pot_* the "
            f"{chk.pot_method} ({chk.ci:.0%} interval), n_outside the recorded sea states "
            f"outside the contour ({chk.record_years:.1f} years)  (points: --format csv or json)"
        ),
    )
    if sc is not None:
        click.echo()
        diff = (sc[0] - sc[1]).abs().to_numpy().max()
        emit(
            sc[0].mul(1000).round(2).reset_index(),
            fmt,
            title=f"scatter diagram from the model [per mille]; the record's own differs by at "
            f"most {1000 * diff:.2f} per mille in a cell",
        )


def _scatter_pair(df: pd.DataFrame, model) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Model and record scatter diagrams on the same 0.5 m x 1 s cells (probabilities)."""
    import numpy as np
    import pandas as pd

    from wxops.operability.scatter import scatter_diagram

    h = df["hs"].to_numpy(float)
    he = np.arange(0.0, np.nanmax(h) + 0.5 + 1e-9, 0.5)
    te = np.arange(0.0, np.nanmax(df[model.period].to_numpy(float)) + 1.0 + 1e-9, 1.0)
    rec = scatter_diagram(df, period=model.period, hs_edges=he, t_edges=te)
    tot = rec.total
    record = pd.DataFrame(
        tot / tot.sum(),
        index=pd.Index(he[:-1], name="hs_low_m"),
        columns=pd.Index(te[:-1], name=f"{model.period}_low_s"),
    )
    return model.scatter(he, te), record


@click.command()
@click.argument("site")
@spec_options(DESIGN)
@_series_options
@format_option
@pass_app
def design(app: AppContext, site: str, kind, dataset, start, end, fmt, **values) -> None:
    """Design Hs and Tz range of a weather-unrestricted operation (RP-H103 8.5.1.1, 4.3.2.1).

    \b
    Examples:
      wxops design field --t-r 120 --months Jun-Aug --return-period 10
      wxops design field --t-r 240 --months Nov-Feb --return-period 10 --format json
      wxops design field --t-r 96 --return-period 1 --method gev

    The characteristic Hs is the T-year value of the months (extremes of that
    period); the Tz range is 8.9 sqrt(Hs/g) <= Tz <= 13 s (4.3.2.1).
    """
    _params, kernel = spec_params(DESIGN, values)
    df = _load(app, site, kind, dataset, start, end)
    out = DESIGN.run(df, **kernel)
    for w in out["warnings"]:
        click.echo(f"warning: {w}", err=True)
    if fmt == "json":
        emit(out, fmt)
        return
    row = {
        k: out[k]
        for k in (
            "hs_design_m",
            "ci_low_m",
            "ci_high_m",
            "return_period_y",
            "months",
            "t_r_h",
            "tz_min_s",
            "tz_max_s",
        )
    }
    emit(
        [row],
        fmt,
        title=f"{site}: design sea state for a weather-unrestricted operation; {out['method']}",
    )
    if fmt == "table":
        for n in out["notes"]:
            click.echo(f"note: {n}")


@click.group()
def climate() -> None:
    """Planner tables: hours below thresholds, window starts through the year (docs/methods.md 2.5, 3).

    \b
    Examples:
      wxops climate hours-below field --thresholds 1,1.5,2
      wxops climate window-starts field --criterion 'hs < 2' --duration 24
    """


@climate.command("hours-below")
@click.argument("site")
@spec_options(HOURS_BELOW)
@_series_options
@format_option
@pass_app
def hours_below_cmd(app: AppContext, site: str, kind, dataset, start, end, fmt, **values) -> None:
    """Hours (and share of time) below each threshold per year or month.

    \b
    Examples:
      wxops climate hours-below field --thresholds 1,1.5,2
      wxops climate hours-below field --by year --per-year --format csv
      wxops climate hours-below field --variable wind_speed --thresholds 10,15 --format json

    Default: per threshold (and month) the min / mean / max and P10 / P50 / P90 of
    the hours across years with data for at least 90 % of the period.
    """
    params, kernel = spec_params(HOURS_BELOW, values)
    df = _load(app, site, kind, dataset, start, end)
    out = HOURS_BELOW.run(df, **kernel)
    by = params["by"]
    emit(
        out,
        fmt,
        title=f"{site}: hours with {params['variable']} below each threshold "
        f"({'per year' if by == 'year' else 'per month'}; steps with data only)",
    )


@climate.command("window-starts")
@click.argument("site")
@spec_options(WINDOW_STARTS)
@_series_options
@format_option
@pass_app
def window_starts_cmd(app: AppContext, site: str, kind, dataset, start, end, fmt, **values) -> None:
    """Probability that a weather window starts on each day or week of the year.

    \b
    Examples:
      wxops climate window-starts field --criterion 'hs < 2' --duration 24
      wxops climate window-starts field --criterion 'hs < 1.5' --duration 12 --by day --format csv

    p_start = fraction of the years in which a window of the duration begins in
    that day / week (docs/methods.md 2.5 "begins").
    """
    params, kernel = spec_params(WINDOW_STARTS, values)
    df = _load(app, site, kind, dataset, start, end)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", WxopsWarning)
        out = WINDOW_STARTS.run(df, **kernel)
    for w in caught:
        if issubclass(w.category, WxopsWarning):
            click.echo(f"warning: {w.message}", err=True)
    emit(
        out,
        fmt,
        title=f"{site}: probability that a {params['duration_h']:g}-h window with "
        f"{out.attrs['criterion']} starts in each {params['by']} of the year",
    )


COMMANDS = [contours, design, climate]
