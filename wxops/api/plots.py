"""The figures of :class:`wxops.api.Result`'s ``.plot.<kind>()``: the report's own figure functions.

Each takes the result (and keywords such as ``caption``) and returns a matplotlib Figure;
matplotlib and the report modules load only when a plot is drawn.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from wxops.api.result import Result


def _threshold_plot(r: Result, **kw: Any) -> Any:
    """tau_c and Nc against the threshold of a sweep (``hs=[1, 1.5, 2]``), for one period."""
    import re

    from wxops.reports.plots.persistence import threshold_figure

    t = r.table
    period = kw.pop("period", "all" if (t["period"] == "all").any() else t["period"].iloc[0])
    t = t[t["period"] == period].copy()
    t["threshold"] = [
        float(m.group(1)) if (m := re.search(r"<=?\s*([0-9.]+)", str(c))) else float("nan")
        for c in t["criterion"]
    ]
    return threshold_figure(t, kw.pop("variable", "hs"), kw.pop("caption", f"{r.title}, {period}"))


def _heatmap_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.persistence import window_heatmap_figure

    crit = kw.pop("criterion", str(r.table["criterion"].iloc[0]))
    one = r.table[r.table["criterion"].astype(str) == crit]
    return window_heatmap_figure(one, crit, kw.pop("caption", f"{r.title}: {crit}"))


def _return_level_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.climate import return_level_figure

    return return_level_figure(r.table, r.meta.get("variable", "hs"), kw.pop("caption", r.title))


def _operability_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.scatter import operability_bars_figure

    return operability_bars_figure(r.table, kw.pop("caption", r.title))


def _percentiles_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.campaign import percentiles_figure

    return percentiles_figure(r.table, r.meta.get("network", ""), kw.pop("caption", r.title))


def _exceedance_plot(r: Result, **kw: Any) -> Any:
    from wxops.activities.aggregate import exceedance
    from wxops.reports.plots.campaign import exceedance_figure

    curves = exceedance(r.raw, by=r.meta.get("by", "month"))
    return exceedance_figure(curves, r.meta.get("network", ""), kw.pop("caption", r.title))


def _fit_plot(r: Result, **kw: Any) -> Any:
    """Goodness of fit of the year and (``periods=[...]``) of the periods."""
    from wxops.reports.plots.extremes import extremes_fit_figure

    return extremes_fit_figure(
        r.raw, kw.pop("periods", None), caption=kw.pop("caption", r.title), **kw
    )


def _diagnostics_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.extremes import threshold_diagnostics_figure

    if r.diagnostics is None:
        raise ValueError("no threshold diagnostics: call extremes(..., diagnostics=True)")
    return threshold_diagnostics_figure(r.diagnostics, caption=kw.pop("caption", r.title), **kw)


def _contour_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.extremes import contour_figure

    p = r.meta["period"]
    cs = [(t, g[["hs", p]].reset_index(drop=True)) for t, g in r.table.groupby("return_period_y")]
    return contour_figure(cs, r.data, caption=kw.pop("caption", r.title), checks=r.diagnostics)


def _design_plot(r: Result, **kw: Any) -> Any:
    """The fit behind the design value: the fit_extremes call design_criteria makes, with the
    same inputs (drawn on request only)."""
    import warnings

    from wxops.reports.plots.extremes import extremes_fit_figure
    from wxops.weather.errors import WxopsWarning
    from wxops.weather.extremes.analysis import fit_extremes

    m = r.meta
    whole = len(m["months_list"]) == 12
    opts: dict[str, Any] = {k: m[k] for k in ("ci", "seed") if k in m}
    season: dict[str, Any] = (
        {} if whole else {"by": "season", "seasons": [f"ops={m['months_arg']}"]}
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WxopsWarning)
        res = fit_extremes(
            r.data,
            "hs",
            method=m["method_id"],
            return_periods=[m["return_period_y"]],
            n_boot=m["n_boot"],
            **season,
            **opts,
        )
    return extremes_fit_figure(res, ["all" if whole else "ops"], caption=kw.pop("caption", r.title))


def _tide_plot(r: Result, **kw: Any) -> Any:
    """The predicted tide (with the measured record of a fit, the windows of a window result)."""
    import pandas as pd

    from wxops.reports.plots.tide import tide_prediction_figure

    data = r.data
    windows = r.table if r.kind == "tide_windows" else pd.DataFrame(columns=["start", "end"])
    measured = data["water_level"] if r.kind == "tide_fit" and "water_level" in data else None
    return tide_prediction_figure(
        data[["tide"]],
        windows,
        kw.pop("criterion", r.meta.get("criterion", "")),
        kw.pop("caption", r.title),
        measured=measured,
        datum=getattr(r.raw, "datum", ""),
    )


def _synth_bic_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.synth import bic_figure

    return bic_figure(r.meta["bic"], int(r.meta["order"]), kw.pop("caption", r.title))


def _synth_year_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.synth import synthetic_year_figure

    return synthetic_year_figure(
        r.meta["record"], r.data, kw.pop("variable", "hs"), kw.pop("caption", r.title)
    )


def _synth_check_plot(group: str) -> Any:
    def plot(r: Result, **kw: Any) -> Any:
        from wxops.reports.plots.synth import check_group_figure

        return check_group_figure(r.table, r.raw.blocks, group, kw.pop("caption", r.title))

    return plot
