"""The Python API for notebooks and scripts: ``wxops.open(db)`` and result objects.

::

    import wxops
    study = wxops.open("wxops.duckdb")          # a store made by `wxops ingest` / `wxops demo`
    site = study.site("nora10")
    res = site.windows(hs=[1.5, 2.0], durations_h=[12, 24], by="month")
    res.table                                     # tidy DataFrame, as `wxops windows --format csv`
    res.plot.heatmap()                            # the report's figure (matplotlib Figure)

Every analysis returns a :class:`Result`: ``.table`` (the tidy table the CLI prints and the
report renders, one row per criterion x period x ...), ``.data`` (what it was computed from:
the series, or the per-start frame of a simulation), ``.fits`` where distributions were fitted
(scipy frozen distributions), a one-screen ``repr`` and ``_repr_html_`` for Jupyter, and
``.plot.<kind>()`` built on the report's own figure functions.

The store is opened read-only unless something is written (:meth:`Study.ingest`), so a notebook
never blocks the nightly job for longer than one query.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["open", "Study", "Site", "Result"]


def open(db: str | Path) -> Study:
    """Open a wxops store (a DuckDB file) for analysis.

    Parameters
    ----------
    db : path of the store (``wxops.duckdb``); it must exist (use :meth:`Study.create` for a new one).
    """
    return Study(Path(db))


@dataclass
class Study:
    """A store and the sites in it."""

    path: Path

    @classmethod
    def create(cls, db: str | Path) -> Study:
        """A new (or existing) store at ``db``, created with its schema."""
        from wxops.weather.store import Store

        Store(db).close()
        return cls(Path(db))

    def _store(self, write: bool = False):
        from wxops.weather.store import Store

        return Store(self.path, read_only=not write)

    def sites(self) -> Any:
        """The sites as a DataFrame (name, lat, lon, datasets, span), as ``wxops sites``."""
        import pandas as pd

        store = self._store()
        try:
            return pd.DataFrame(store.sites())
        finally:
            store.close()

    def site(self, name: str) -> Site:
        """One site; analyses on it read its series once and reuse it."""
        return Site(self, name)

    def ingest(self, files: Sequence[str | Path], *, site: str, **options: Any) -> Any:
        """Ingest files into the store (as ``wxops ingest``); returns the ingest summary."""
        from wxops.weather.ingest import ingest_files

        store = self._store(write=True)
        try:
            return ingest_files(store, [Path(f) for f in files], site=site, **options)
        finally:
            store.close()

    def __repr__(self) -> str:
        return f"<wxops.Study {self.path}>"


@dataclass
class Site:
    """A site of a :class:`Study`: its series and the analyses of RP-H103 Section 8."""

    study: Study
    name: str
    _cache: dict[tuple, Any] = field(default_factory=dict, repr=False)

    def series(
        self,
        variables: Sequence[str] | None = None,
        *,
        dataset: str | None = None,
        kind: str | None = None,
        start: Any = None,
        end: Any = None,
    ) -> Any:
        """The site's regular UTC series (canonical names and units, NaN = missing)."""
        key = (tuple(variables or ()), dataset, kind, start, end)
        if key not in self._cache:
            store = self.study._store()
            try:
                self._cache[key] = store.series(
                    self.name, variables, start, end, kind=kind, dataset=dataset
                )
            finally:
                store.close()
        return self._cache[key]

    # -- statistics (weather) -------------------------------------------------------------
    def persistence(
        self,
        hs: Iterable[float] | None = None,
        criterion: str | Sequence[str] | None = None,
        *,
        by: str = "all",
        dataset: str | None = None,
        **options: Any,
    ) -> Result:
        """Persistence statistics per criterion and period (RP-H103 8.5.2; docs/methods.md 2).

        ``options`` are those of :func:`wxops.weather.persistence.persistence_table`
        (``mode``, ``max_gap_h``, ``weibull``, ``t_prime_h``, ``seasons``). ``.table``: its
        :func:`~wxops.weather.persistence.tidy` form (Weibull fits as ``wc_*`` / ``ws_*``
        columns, as ``wxops persistence --format csv``); ``.raw``: the nested table (the
        JSON form); ``.fits``: the calm fits as scipy distributions.
        """
        from wxops.weather.persistence import persistence_table, tidy

        df = self.series(dataset=dataset)
        nested = persistence_table(df, _criteria(hs, criterion), by=by, **options)
        table = tidy(nested)  # the columns of `wxops persistence --format csv`
        return Result(
            "persistence",
            f"persistence at {self.name}",
            table,
            df,
            fits=_weibull_fits(table),
            raw=nested,
            plots={"threshold": _threshold_plot},
        )

    def windows(
        self,
        hs: Iterable[float] | None = None,
        criterion: str | Sequence[str] | None = None,
        *,
        durations_h: Iterable[float] = (12, 24, 48),
        by: str = "all",
        dataset: str | None = None,
        **options: Any,
    ) -> Result:
        """Weather-window statistics per criterion, duration and period (docs/methods.md 2.5)."""
        from wxops.weather.windows import window_table

        df = self.series(dataset=dataset)
        table = window_table(df, _criteria(hs, criterion), list(durations_h), by=by, **options)
        return Result(
            "windows",
            f"weather windows at {self.name}",
            table,
            df,
            plots={"heatmap": _heatmap_plot},
        )

    def extremes(
        self,
        variable: str = "hs",
        *,
        by: str = "all",
        method: str = "pot",
        diagnostics: bool = False,
        dataset: str | None = None,
        **options: Any,
    ) -> Result:
        """Return values for the year and per period (docs/methods.md 3; docs/methods.md 10).

        One :func:`wxops.weather.extremes.fit_extremes` call (``by`` = ``all`` | ``season`` |
        ``month``, ``method`` = ``pot`` | ``gev`` | ``weibull3``; ``options`` are its other
        keywords: ``seasons``, ``sectors``, ``annual``, ``return_periods``, ``n_boot``, ...).
        ``.table``: the rows of ``wxops extremes`` (the year first, derived from the
        periods); ``.meta["warnings"]``: the warning texts (record length, ``record maximum``,
        ``second population``, ``inconsistent``); ``.diagnostics``: the threshold
        diagnostics (mean residual life, parameter stability) when ``diagnostics=True``;
        ``.raw``: the :class:`~wxops.weather.extremes.ExtremesResult`. Plots:
        ``return_levels``, ``fit`` (goodness of fit), ``diagnostics``.
        """
        import warnings

        from wxops.weather.errors import WxopsWarning
        from wxops.weather.extremes import fit_extremes

        df = self.series(dataset=dataset)
        with warnings.catch_warnings():  # they are in .meta["warnings"]
            warnings.simplefilter("ignore", WxopsWarning)
            res = fit_extremes(
                df, variable, by=by, method=method, diagnostics=diagnostics, **options
            )
        return Result(
            "extremes",
            f"{variable} return values at {self.name}",
            res.table,
            df,
            meta={"variable": variable, "by": by, "method": method, "warnings": list(res.warnings)},
            raw=res,
            diagnostics=res.diagnostics,
            plots={
                "return_levels": _return_level_plot,
                "fit": _fit_plot,
                "diagnostics": _diagnostics_plot,
            },
        )

    def contours(
        self,
        return_periods: Iterable[float] = (1, 10, 100),
        *,
        period: str | None = None,
        sea_state_h: float = 3.0,
        n_points: int = 180,
        dataset: str | None = None,
    ) -> Result:
        """IFORM environmental contours of the DNV-RP-C205 joint model (docs/methods.md 10).

        :func:`wxops.weather.longterm.fit_joint_model` (``period`` = ``tz`` | ``tp``, default
        ``tz`` when present) and :func:`~wxops.weather.longterm.iform_contour` per return
        period [years] for sea states of ``sea_state_h`` [h]. ``.table``: one row per point
        (``return_period_y``, ``hs`` [m], ``tz`` or ``tp`` [s]); ``.raw``: the
        :class:`~wxops.weather.longterm.JointModel`; ``.meta["model"]`` its parameters.
        Plot: ``contours`` (over the record's sea states).
        """
        import pandas as pd

        from wxops.weather.longterm import fit_joint_model, iform_contour

        df = self.series(dataset=dataset)
        model = fit_joint_model(df, period=period)
        parts = [
            iform_contour(model, float(t), sea_state_h=sea_state_h, n_points=n_points).assign(
                return_period_y=float(t)
            )
            for t in return_periods
        ]
        table = pd.concat(parts, ignore_index=True)[["return_period_y", "hs", model.period]]
        return Result(
            "contours",
            f"IFORM contours at {self.name}",
            table,
            df,
            meta={"model": model.as_dict(), "sea_state_h": sea_state_h, "period": model.period},
            raw=model,
            plots={"contours": _contour_plot},
        )

    def design(
        self,
        *,
        t_r_h: float,
        months: str = "Jan-Dec",
        return_period_y: float = 10.0,
        method: str = "pot",
        n_boot: int = 200,
        dataset: str | None = None,
        **options: Any,
    ) -> Result:
        """Design sea state of a weather-unrestricted operation (RP-H103 8.5.1.1, 4.3.2.1).

        :func:`wxops.weather.longterm.design_criteria`: the ``return_period_y``-year Hs of
        ``months`` (``Mon-Mon``) for an operation of reference period ``t_r_h`` [h], with the
        Tz range. ``.table``: one row (``hs_design_m``, ``ci_low_m``, ``ci_high_m``,
        ``tz_min_s``, ``tz_max_s``, ...); ``.meta``: the whole dict (``notes``,
        ``warnings``). Plot: ``fit`` (the goodness of fit of the months' extremes).
        """
        import pandas as pd

        from wxops.weather.longterm import design_criteria

        df = self.series(dataset=dataset)
        d = design_criteria(
            df,
            t_r_h=t_r_h,
            months=months,
            return_period_y=return_period_y,
            method=method,
            n_boot=n_boot,
            **options,
        )
        table = pd.DataFrame([{k: v for k, v in d.items() if not isinstance(v, list | dict)}])
        return Result(
            "design",
            f"design sea state at {self.name}, {months}",
            table,
            df,
            meta={**d, "method_id": method, "months_arg": months, "n_boot": n_boot, **options},
            plots={"fit": _design_plot},
        )

    # -- operability ----------------------------------------------------------------------
    def operability(
        self,
        limit: str | Path | Sequence[str | Path],
        *,
        by: str = "month",
        dataset: str | None = None,
        **options: Any,
    ) -> Result:
        """Operability per limit (a limiting-Hs table file or ``"wind_speed_max=15"``) and period
        (docs/methods.md 5)."""
        from wxops.operability.limits import load_limit_table
        from wxops.operability.operability import operability_series, parse_limit

        df = self.series(dataset=dataset)
        items = [limit] if isinstance(limit, str | Path) else list(limit)
        # a limiting-Hs table file, or a scalar limit such as "wind_speed_max=15"
        crits = [
            parse_limit(str(x))
            if "=" in str(x) and not Path(str(x)).exists()
            else load_limit_table(x)
            for x in items
        ]
        table = operability_series(df, crits, by=by, **options)
        return Result(
            "operability",
            f"operability at {self.name}",
            table,
            df,
            plots={"bars": _operability_plot},
        )

    # -- activities -----------------------------------------------------------------------
    def simulate(
        self, network: str | Path, *, by: str = "month", dataset: str | None = None, **options: Any
    ) -> Result:
        """Simulate an activity network from every daily start (RP-H103 8.5.3; docs/methods.md 6).

        ``.table`` is the per-period summary (P10/P50/P90 of duration and waiting), ``.data``
        the per-start frame, ``.raw`` the :class:`~wxops.activities.simulate.SimulationResult`.
        """
        from wxops.activities.aggregate import summarise
        from wxops.activities.network import load_network
        from wxops.activities.simulate import simulate

        net = load_network(network)
        df = self.series(dataset=dataset)
        result = simulate(df, net, **options)
        table = summarise(result, by=by)
        per_start = _per_start(result)
        return Result(
            "simulation",
            f"{net.name} at {self.name}",
            table,
            per_start,
            meta={"by": by, "network": net.name},
            raw=result,
            plots={"percentiles": _percentiles_plot, "exceedance": _exceedance_plot},
        )

    def __repr__(self) -> str:
        return f"<wxops.Site {self.name!r} in {self.study.path}>"


class _PlotAccessor:
    """``result.plot.<kind>()``: the report's figures for this result."""

    def __init__(self, result: Result):
        self._result = result

    def __dir__(self) -> list[str]:
        return sorted(self._result.plots)

    def __getattr__(self, kind: str) -> Callable[..., Any]:
        plots = self._result.plots
        if kind not in plots:
            raise AttributeError(
                f"no plot {kind!r} for a {self._result.kind} result "
                f"(available: {', '.join(sorted(plots)) or 'none'})"
            )
        return lambda **kw: plots[kind](self._result, **kw)

    def __call__(self, **kw: Any) -> Any:
        """The first (main) plot of the result."""
        first = next(iter(self._result.plots), None)
        if first is None:
            raise TypeError(f"a {self._result.kind} result has no plot")
        return getattr(self, first)(**kw)


@dataclass
class Result:
    """An analysis result.

    Attributes
    ----------
    kind : ``persistence``, ``windows``, ``extremes``, ``contours``, ``design``,
        ``operability`` or ``simulation``.
    title : one line saying what and where.
    table : the tidy table (the columns the CLI's ``--format csv`` and the report use).
    data : what the table was computed from (the series, or the per-start frame).
    fits : fitted distributions, ``{(criterion, period): scipy frozen distribution}``.
    meta : small facts about the run (variable, breakdown, network name).
    raw : the library's own result object, where it has one.
    diagnostics : extra tables of the analysis (the threshold diagnostics of ``extremes``).
    """

    kind: str
    title: str
    table: Any
    data: Any = None
    fits: dict[Any, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    raw: Any = None
    diagnostics: Any = None
    plots: dict[str, Callable[..., Any]] = field(default_factory=dict, repr=False)

    @property
    def plot(self) -> _PlotAccessor:
        return _PlotAccessor(self)

    def to_frame(self) -> Any:
        return self.table

    def _split(self) -> tuple[dict[str, Any], Any]:
        """Columns with one value in every row (the data basis) apart from the varying ones."""
        t = self.table
        if len(t) < 2:
            return {}, t
        const = [
            c
            for c in t.columns
            if t[c]
            .map(lambda v: v if isinstance(v, str | int | float) or v is None else repr(v))
            .nunique(dropna=False)
            == 1
        ]
        nested = [
            c
            for c in t.columns
            if c not in const and t[c].map(lambda v: isinstance(v, dict | list)).any()
        ]  # fits and curves: see .table / .fits
        return {c: t[c].iloc[0] for c in const}, t.drop(columns=const + nested)

    def __repr__(self) -> str:
        import pandas as pd

        basis, varying = self._split()
        head = ", ".join(f"{k}={v}" for k, v in list(basis.items())[:8])
        with pd.option_context(
            "display.max_columns",
            10,
            "display.width",
            110,
            "display.max_colwidth",
            20,
            "display.precision",
            4,
        ):
            body = varying.head(12).to_string(index=False)
        more = (
            f"\n... {len(self.table)} rows x {self.table.shape[1]} columns (.table)"
            if len(self.table) > 12 or varying.shape[1] > 10
            else ""
        )
        return f"<wxops {self.kind}: {self.title}>\n{head}\n{body}{more}"

    def _repr_html_(self) -> str:
        import html

        basis, varying = self._split()
        head = ", ".join(f"{html.escape(str(k))}={html.escape(str(v))}" for k, v in basis.items())
        more = f"<p>{len(self.table)} rows (.table)</p>" if len(self.table) > 50 else ""
        return (
            f"<p><b>wxops {html.escape(self.kind)}</b>: {html.escape(self.title)}</p>"
            f"<p><small>{head}</small></p>"
            + varying.head(50).to_html(index=False, float_format=lambda x: f"{x:.4g}")
            + more
        )


# -- helpers ---------------------------------------------------------------------------------
def _criteria(hs: Iterable[float] | None, criterion: str | Sequence[str] | None) -> list[Any]:
    from wxops.weather.criteria import hs_criteria

    if (hs is None) == (criterion is None):
        raise ValueError("give either hs=[...] thresholds or criterion='hs < 2 and ...'")
    if hs is not None:
        return hs_criteria([float(h) for h in hs])
    return [criterion] if isinstance(criterion, str) else list(criterion or [])


def _weibull_fits(table: Any) -> dict[Any, Any]:
    """The calm-duration Weibull fits as scipy ``weibull_min`` frozen distributions [h]."""
    from scipy import stats

    from wxops.weather.persistence import fit_of

    out: dict[Any, Any] = {}
    for _, row in table.iterrows():  # criteria x periods: a few rows
        fit = fit_of(row, "calm")
        if fit is not None and fit.get("shape") and fit.get("scale_h"):
            out[(row["criterion"], row["period"])] = stats.weibull_min(
                fit["shape"], scale=fit["scale_h"]
            )
    return out


def _per_start(result: Any) -> Any:
    import pandas as pd

    return pd.DataFrame(
        {
            "start": result.start,
            "end": result.end,
            "duration_h": result.duration_h,
            "wow_h": result.wow_h,
        }
    )


def _threshold_plot(r: Result, **kw: Any) -> Any:
    """tau_c and Nc against the threshold of a sweep (``hs=[1, 1.5, 2]``), for one period."""
    import re

    from wxops.reports.plots_persistence import threshold_figure

    t = r.table
    period = kw.pop("period", "all" if (t["period"] == "all").any() else t["period"].iloc[0])
    t = t[t["period"] == period].copy()
    t["threshold"] = [
        float(m.group(1)) if (m := re.search(r"<=?\s*([0-9.]+)", str(c))) else float("nan")
        for c in t["criterion"]
    ]
    return threshold_figure(t, kw.pop("variable", "hs"), kw.pop("caption", f"{r.title}, {period}"))


def _heatmap_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots_persistence import window_heatmap_figure

    crit = kw.pop("criterion", str(r.table["criterion"].iloc[0]))
    one = r.table[r.table["criterion"].astype(str) == crit]
    return window_heatmap_figure(one, crit, kw.pop("caption", f"{r.title}: {crit}"))


def _return_level_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots_climate import return_level_figure

    return return_level_figure(r.table, r.meta.get("variable", "hs"), kw.pop("caption", r.title))


def _operability_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots_scatter import operability_bars_figure

    return operability_bars_figure(r.table, kw.pop("caption", r.title))


def _percentiles_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots_campaign import percentiles_figure

    return percentiles_figure(r.table, r.meta.get("network", ""), kw.pop("caption", r.title))


def _exceedance_plot(r: Result, **kw: Any) -> Any:
    from wxops.activities.aggregate import exceedance
    from wxops.reports.plots_campaign import exceedance_figure

    curves = exceedance(r.raw, by=r.meta.get("by", "month"))
    return exceedance_figure(curves, r.meta.get("network", ""), kw.pop("caption", r.title))


def _fit_plot(r: Result, **kw: Any) -> Any:
    """Goodness of fit of the year and (``periods=[...]``) of the periods."""
    from wxops.reports.plots_extremes import extremes_fit_figure

    return extremes_fit_figure(
        r.raw, kw.pop("periods", None), caption=kw.pop("caption", r.title), **kw
    )


def _diagnostics_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots_extremes import threshold_diagnostics_figure

    if r.diagnostics is None:
        raise ValueError("no threshold diagnostics: call extremes(..., diagnostics=True)")
    return threshold_diagnostics_figure(r.diagnostics, caption=kw.pop("caption", r.title), **kw)


def _contour_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots_extremes import contour_figure

    p = r.meta["period"]
    cs = [(t, g[["hs", p]].reset_index(drop=True)) for t, g in r.table.groupby("return_period_y")]
    return contour_figure(cs, r.data, caption=kw.pop("caption", r.title))


def _design_plot(r: Result, **kw: Any) -> Any:
    """The fit behind the design value: the fit_extremes call design_criteria makes, with the
    same inputs (drawn on request only)."""
    import warnings

    from wxops.reports.plots_extremes import extremes_fit_figure
    from wxops.weather.errors import WxopsWarning
    from wxops.weather.extremes import fit_extremes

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
