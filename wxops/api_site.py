"""A site of the Python API (:mod:`wxops.api`): its series and the analyses of RP-H103 Section 8.

Each analysis calls the library function the CLI command calls and returns a
:class:`~wxops.api_result.Result` with the plots that fit it (:mod:`wxops.api_plots`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wxops.api_plots import (
    _contour_plot,
    _design_plot,
    _diagnostics_plot,
    _exceedance_plot,
    _fit_plot,
    _heatmap_plot,
    _operability_plot,
    _percentiles_plot,
    _return_level_plot,
    _synth_bic_plot,
    _synth_check_plot,
    _synth_year_plot,
    _threshold_plot,
)
from wxops.api_result import Result

if TYPE_CHECKING:
    from wxops.api import Study

__all__ = ["Site"]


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
        if df.attrs.get("kind") == "synthetic":  # P50/P90 with their band across blocks
            from wxops.commands.synth import campaign_bands

            store = self.study._store()
            try:
                table = campaign_bands(store, df, result, by, table)
            finally:
                store.close()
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

    # -- synthetic long records (docs/methods.md 14) ---------------------------------------
    def synth_fit(
        self,
        variables: Sequence[str] | None = None,
        *,
        order_max: int = 24,
        order: int | None = None,
        dataset: str | None = None,
        max_gap_h: float = 6.0,
    ) -> Result:
        """Fit the synthetic-record model and store it with the site (``wxops synth fit``).

        ``.table``: the fit's facts (key, value); ``.raw``: the
        :class:`~wxops.weather.synth.SynthModel`; ``.meta``: ``model_id``, ``order``, ``bic``.
        """
        import pandas as pd

        from wxops.weather.synth.site import fit_site, fit_summary

        store = self.study._store(write=True)
        try:
            model_id, model = fit_site(
                store,
                self.name,
                variables=variables,
                order_max=order_max,
                order=order,
                dataset=dataset,
                max_gap_h=max_gap_h,
            )
        finally:
            store.close()
        out = fit_summary(model_id, model)
        table = pd.DataFrame(
            [{"key": k, "value": v} for k, v in out.items() if k not in ("bic", "columns")]
        )
        return Result(
            "synth_fit",
            f"synthetic-record model {model_id} of {self.name}",
            table,
            meta={"model_id": model_id, "order": model.var.order, "bic": out["bic"]},
            raw=model,
            plots={"bic": _synth_bic_plot},
        )

    def synth_run(
        self,
        *,
        years: int,
        seed: int,
        dataset: str,
        model_id: int | None = None,
        residuals: str = "gaussian",
    ) -> Result:
        """Write ``years`` synthetic years as dataset ``dataset`` (``wxops synth run``).

        ``.table``: the run's facts; ``.data``: the synthetic series (when pandas' calendar
        holds it, up to 584 years), ``.meta["record"]``: the record it imitates.
        """
        import pandas as pd

        from wxops.weather.synth.site import run_site
        from wxops.weather.synth.storage import load_model

        store = self.study._store(write=True)
        try:
            rep = run_site(
                store,
                self.name,
                years=years,
                seed=seed,
                dataset=dataset,
                model_id=model_id,
                residuals=residuals,
            )
            _, model = load_model(store, self.name, rep.model_id)
        finally:
            store.close()
        data = self.series(dataset=dataset) if years <= 584 else None
        record = self.series(dataset=model.record.get("dataset"))
        table = pd.DataFrame([{"key": k, "value": v} for k, v in rep.to_dict().items()])
        return Result(
            "synth_run",
            f"synthetic dataset {dataset!r} of {self.name}",
            table,
            data,
            meta={**rep.to_dict(), "record": record},
            plots={"year": _synth_year_plot},
        )

    def synth_check(self, dataset: str) -> Result:
        """The Monte Carlo check of a synthetic dataset (``wxops synth check``).

        ``.table``: one row per statistic (real value, block quantiles, passed);
        ``.diagnostics``: per group ``passed``, ``of``, ``share``; ``.meta["score"]``;
        ``.plot.<group>()`` for each group.
        """
        from wxops.weather.choices import SYNTH_GROUPS
        from wxops.weather.synth.site import check_site

        store = self.study._store()
        try:
            res = check_site(store, self.name, dataset)
        finally:
            store.close()
        return Result(
            "synth_check",
            f"check of synthetic dataset {dataset!r} of {self.name}",
            res.table,
            meta=res.to_dict(),
            raw=res,
            diagnostics=res.groups,
            plots={g: _synth_check_plot(g) for g in SYNTH_GROUPS},
        )

    def __repr__(self) -> str:
        return f"<wxops.Site {self.name!r} in {self.study.path}>"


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
