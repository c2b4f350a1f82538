"""A site of the Python API (:mod:`wxops.api`): its series and the analyses of RP-H103 Section 8.

Each analysis calls the library function the CLI command calls and returns a
:class:`~wxops.api.result.Result` with the plots that fit it (:mod:`wxops.api.plots`).
"""

from __future__ import annotations

import functools
import importlib
import inspect
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from wxops.api.plots import (
    _exceedance_plot,
    _percentiles_plot,
    _synth_bic_plot,
    _synth_check_plot,
    _synth_year_plot,
    _tide_plot,
)
from wxops.api.result import Result

if TYPE_CHECKING:
    from wxops.api import Study

__all__ = ["Site"]

_F = TypeVar("_F", bound=Callable[..., Any])
_CLI_OPTION = re.compile(r"(?<![\w-])--([a-z][a-z0-9-]*)")


def _keywords(own: list[str], library: Sequence[str]) -> list[str] | None:
    """The keywords a method takes: its own, then its library functions' (None: any).

    A library function's required positional parameters (the series, the criteria) are the
    method's to fill, so they are not offered.
    """
    names = list(own)
    for ref in library:
        module, _, name = ref.partition(":")
        params = inspect.signature(getattr(importlib.import_module(module), name)).parameters
        if any(p.kind is p.VAR_KEYWORD for p in params.values()):
            return None
        names += [
            p.name
            for p in params.values()
            if (
                p.kind is p.KEYWORD_ONLY
                or (p.kind is p.POSITIONAL_OR_KEYWORD and p.default is not p.empty)
            )
            and p.name not in names
        ]
    return names


def _in_api_words(exc: Exception) -> Exception | None:
    """The same error naming keywords (``by='day'``) where it named CLI options (``--by``)."""
    text = str(exc)
    api = _CLI_OPTION.sub(lambda m: m.group(1).replace("-", "_") + "=", text)
    return None if api == text else type(exc)(api.replace("= ", "="))


def _api(*library: str) -> Callable[[_F], _F]:
    """An analysis of the API: its errors in the API's words.

    ``library`` names the functions (``"module:function"``) that take the method's
    ``**options``. A keyword that neither the method nor those functions take is a TypeError
    that lists the keywords there are (instead of the library function's "unexpected keyword
    argument"); a :class:`~wxops.weather.errors.WxopsError` that names a CLI option
    (``--by 'day': ...``) names the keyword (``by='day': ...``), as the caller wrote it.
    """

    def wrap(method: _F) -> _F:
        own = [
            p.name
            for p in inspect.signature(method).parameters.values()
            if p.name != "self" and p.kind is not p.VAR_KEYWORD
        ]

        @functools.wraps(method)
        def call(self: Any, *args: Any, **kwargs: Any) -> Any:
            from wxops.weather.errors import WxopsError

            allowed = _keywords(own, library) if library else None
            wrong = [k for k in kwargs if allowed is not None and k not in allowed]
            if wrong:
                raise TypeError(
                    f"Site.{method.__name__}() got unexpected keyword(s) "
                    f"{', '.join(map(repr, wrong))}; its keywords are {', '.join(allowed or ())}"
                )
            try:
                return method(self, *args, **kwargs)
            except WxopsError as exc:
                reworded = _in_api_words(exc)
                if reworded is None:
                    raise
                raise reworded from None

        return call  # type: ignore[return-value]

    return wrap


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

    def __getattr__(self, name: str) -> Any:
        """``Site.<name>(**params)`` of a generic analysis (:mod:`wxops.declared`)."""
        from wxops.declared import specs

        spec = specs().get(name)
        if spec is None or not spec.generic or name.startswith("_"):
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

        def method(*, dataset: str | None = None, **params: Any) -> Result:
            return self._generic(spec, dataset=dataset, **params)

        method.__name__ = method.__qualname__ = name
        method.__doc__ = (
            spec.doc() + "\ndataset : str, default None\n    Dataset name within the site."
        )
        return method

    def __dir__(self) -> list[str]:
        from wxops.declared import generic_specs

        return sorted({*super().__dir__(), *(s.name for s in generic_specs())})

    @_api()
    def _generic(
        self, spec: Any, *, dataset: str | None = None, title: str = "", **params: Any
    ) -> Result:
        """A declared analysis' table as a Result (``title``: default the spec's, at the site)."""
        df, _checked, kernel = self._declared(spec, params, dataset)
        return Result(
            spec.name,
            title or f"{spec.title} at {self.name}",
            spec.run(df, **kernel),
            df,
            plots=spec.plot_functions(),
        )

    # -- statistics (weather) -------------------------------------------------------------
    def _declared(
        self, spec: Any, given: dict[str, Any], dataset: str | None, also: tuple[str, ...] = ()
    ) -> Any:
        """``(series, checked parameters, the kernel's keywords)`` of a declared analysis.

        Unknown keywords are a TypeError listing the spec's (then the method's own ``also`` and
        ``dataset``); a refused combination a ValueError, a bad value an InputError, each
        naming the keywords.
        """
        checked, kernel = self._checked(spec, given, also=(*also, "dataset"))
        return self.series(dataset=dataset), checked, kernel

    @staticmethod
    def _checked(
        spec: Any, given: dict[str, Any], *, also: Sequence[str] = ()
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """``(checked parameters, the kernel's keywords)`` of a declared analysis, in the API's
        words: an unknown keyword a TypeError listing the spec's (and ``also``, the method's
        own), a refused combination a ValueError, a bad value an InputError."""
        from wxops.weather.analysis import ParamError
        from wxops.weather.errors import InputError

        try:
            checked = spec.bind(given, where=f"Site.{spec.name}()", also=tuple(also))
            return checked, spec.kernel_params(checked)
        except ParamError as exc:
            # a value as the caller wrote it (by='day'), a combination by the keywords' names
            named = bool(exc.name)
            text = exc.text(lambda n: f"{n}=" if named else n, api=True)
            raise (ValueError if exc.usage else InputError)(text) from None

    @_api()
    def persistence(
        self,
        hs: Iterable[float] | None = None,
        criterion: str | Sequence[str] | None = None,
        *,
        dataset: str | None = None,
        **params: Any,
    ) -> Result:
        """Persistence statistics per criterion and period (RP-H103 8.5.2; docs/methods.md 2).

        The parameters of :data:`wxops.weather.analyses.PERSISTENCE` (those of
        ``wxops persistence``: ``by``, ``seasons``, ``mode``, ``max_gap_h``, ``weibull``,
        ``t_prime_h``). ``.table``: its :func:`~wxops.weather.persistence.tidy` form (Weibull
        fits as ``wc_*`` / ``ws_*`` columns, as ``wxops persistence --format csv``); ``.raw``:
        the nested table (the JSON form); ``.fits``: the calm fits as scipy distributions.
        """
        from wxops.weather.analyses import PERSISTENCE
        from wxops.weather.persistence import persistence_table, tidy

        given = {"hs": hs, "criterion": criterion or (), **params}
        df, _checked, kernel = self._declared(PERSISTENCE, given, dataset)
        nested = persistence_table(df, **kernel)
        table = tidy(nested)  # the columns of `wxops persistence --format csv`
        return Result(
            "persistence",
            f"persistence at {self.name}",
            table,
            df,
            fits=_weibull_fits(table),
            raw=nested,
            plots=PERSISTENCE.plot_functions(),
        )

    @_api()
    def windows(
        self,
        hs: Iterable[float] | None = None,
        criterion: str | Sequence[str] | None = None,
        *,
        dataset: str | None = None,
        **params: Any,
    ) -> Result:
        """Weather-window statistics per criterion, duration and period (docs/methods.md 2.5).

        The parameters of :data:`wxops.weather.analyses.WINDOWS` (those of ``wxops windows``:
        ``durations_h``, ``by``, ``seasons``, ``max_gap_h``).
        """
        from wxops.weather.analyses import WINDOWS

        given = {"hs": hs, "criterion": criterion or (), **params}
        df, _checked, kernel = self._declared(WINDOWS, given, dataset)
        return Result(
            "windows",
            f"weather windows at {self.name}",
            WINDOWS.run(df, **kernel),
            df,
            plots=WINDOWS.plot_functions(),
        )

    @_api()
    def hours_below(
        self, variable: str = "hs", *, dataset: str | None = None, **params: Any
    ) -> Result:
        """Hours below thresholds per year or month, or their spread across years
        (docs/methods.md 3): the parameters of :data:`wxops.weather.analyses.HOURS_BELOW`
        (``wxops climate hours-below``: ``thresholds``, ``by``, ``per_year``)."""
        from wxops.weather.analyses import HOURS_BELOW

        title = f"hours with {variable} below thresholds at {self.name}"
        return self._generic(HOURS_BELOW, dataset=dataset, title=title, variable=variable, **params)

    @_api()
    def window_starts(self, criterion: str, *, dataset: str | None = None, **params: Any) -> Result:
        """Probability that a window starts on each day or week of the year (docs/methods.md
        2.5): the parameters of :data:`wxops.weather.analyses.WINDOW_STARTS`
        (``wxops climate window-starts``: ``duration_h``, ``by``, ``max_gap_h``)."""
        from wxops.weather.analyses import WINDOW_STARTS

        title = f"window starts ({criterion}) at {self.name}"
        return self._generic(
            WINDOW_STARTS, dataset=dataset, title=title, criterion=criterion, **params
        )

    @_api()
    def extremes(
        self, variable: str = "hs", *, dataset: str | None = None, **params: Any
    ) -> Result:
        """Return values for the year and per period (docs/methods.md 3; docs/methods.md 10).

        The parameters of :data:`wxops.weather.analyses.EXTREMES` (those of
        ``wxops extremes``: ``by`` = ``all`` | ``season`` | ``month``, ``method`` = ``pot`` |
        ``gev`` | ``weibull3``, ``seasons``, ``sectors``, ``annual``, ``return_periods``,
        ``n_boot``, ``seed``, ``diagnostics``, ...). ``.table``: the rows of ``wxops extremes``
        (the year first, derived from the periods); ``.meta["warnings"]``: the warning texts
        (record length, ``record maximum``, ``second population``, ``inconsistent``);
        ``.diagnostics``: the threshold diagnostics (mean residual life, parameter stability)
        when ``diagnostics=True``; ``.raw``: the
        :class:`~wxops.weather.extremes.result.ExtremesResult`. Plots: ``return_levels``,
        ``fit`` (goodness of fit), ``diagnostics``.
        """
        import warnings

        from wxops.weather.analyses import EXTREMES
        from wxops.weather.errors import WxopsWarning

        df, checked, kernel = self._declared(EXTREMES, {"variable": variable, **params}, dataset)
        with warnings.catch_warnings():  # they are in .meta["warnings"]
            warnings.simplefilter("ignore", WxopsWarning)
            res = EXTREMES.run(df, **kernel)
        return Result(
            "extremes",
            f"{variable} return values at {self.name}",
            res.table,
            df,
            meta={
                "variable": variable,
                "by": checked["by"],
                "method": checked["method"],
                "warnings": list(res.warnings),
            },
            raw=res,
            diagnostics=res.diagnostics,
            plots=EXTREMES.plot_functions(),
        )

    @_api()
    def contours(self, *, dataset: str | None = None, **params: Any) -> Result:
        """IFORM environmental contours of the DNV-RP-C205 joint model (docs/methods.md 10).

        The parameters of :data:`wxops.weather.analyses.CONTOURS` (those of
        ``wxops contours``: ``return_periods`` [years], ``period`` = ``tz`` | ``tp`` (default
        ``tz`` when present), ``sea_state_h`` [h], ``n_points``, ``marginal`` ``weibull`` or
        ``tail`` (the tail-consistent Hs marginal above ``tail_quantile``), ``n_boot``).
        ``.table``: one row per point (``return_period_y``, ``hs`` [m], ``tz`` or ``tp`` [s]);
        ``.diagnostics``: the contours against the extremes
        (:func:`~wxops.weather.longterm.contour_checks`: the marginal's N-year Hs, the POT/GPD
        estimate with its interval, the record maximum, the sea states outside);
        ``.meta["warnings"]`` its findings; ``.raw``: the
        :class:`~wxops.weather.longterm.JointModel`; ``.meta["model"]`` its parameters.
        Plot: ``contours`` (over the record's sea states).
        """
        from wxops.weather.analyses import CONTOURS

        df, checked, kernel = self._declared(CONTOURS, params, dataset)
        res = CONTOURS.run(df, **kernel)
        model, chk = res.model, res.checks
        return Result(
            "contours",
            f"IFORM contours at {self.name}",
            res.table(),
            df,
            meta={
                "model": model.as_dict(),
                "sea_state_h": checked["sea_state_h"],
                "period": model.period,
                "marginal": model.describe_marginal(),
                "pot_method": chk.pot_method,
                "warnings": chk.warnings,
            },
            raw=model,
            diagnostics=chk.table,
            plots=CONTOURS.plot_functions(),
        )

    @_api()
    def design(self, *, dataset: str | None = None, **params: Any) -> Result:
        """Design sea state of a weather-unrestricted operation (RP-H103 8.5.1.1, 4.3.2.1).

        The parameters of :data:`wxops.weather.analyses.DESIGN` (those of ``wxops design``):
        the ``return_period_y``-year Hs of ``months`` (``Mon-Mon``) for an operation of
        reference period ``t_r_h`` [h], with the Tz range. ``.table``: one row
        (``hs_design_m``, ``ci_low_m``, ``ci_high_m``, ``tz_min_s``, ``tz_max_s``, ...);
        ``.meta``: the whole dict (``notes``, ``warnings``). Plot: ``fit`` (the goodness of
        fit of the months' extremes).
        """
        import pandas as pd

        from wxops.weather.analyses import DESIGN

        df, checked, kernel = self._declared(DESIGN, params, dataset)
        d = DESIGN.run(df, **kernel)
        table = pd.DataFrame([{k: v for k, v in d.items() if not isinstance(v, list | dict)}])
        return Result(
            "design",
            f"design sea state at {self.name}, {checked['months']}",
            table,
            df,
            meta={**d, "method_id": checked["method"], "months_arg": checked["months"]}
            | {k: checked[k] for k in ("n_boot", "ci", "seed")},
            plots=DESIGN.plot_functions(),
        )

    # -- operability ----------------------------------------------------------------------
    @_api()
    def operability(
        self,
        limit: str | Path | Sequence[str | Path],
        *,
        dataset: str | None = None,
        **params: Any,
    ) -> Result:
        """Operability per limit (a limiting-Hs table file or ``"wind_speed_max=15"``), method and
        period (docs/methods.md 5).

        The parameters of :data:`wxops.operability.analyses.OPERABILITY` (those of
        ``wxops operability``: ``combine``, ``by``, ``method`` = ``series`` | ``scatter`` |
        ``both``, ``cell``, ``hs_step``, ``t_step``, ``heading_deg``, ``gamma``).
        """
        from wxops.operability.analyses import OPERABILITY

        df, _checked, kernel = self._declared(OPERABILITY, {"limit": limit, **params}, dataset)
        return Result(
            "operability",
            f"operability at {self.name}",
            OPERABILITY.run(df, **kernel),
            df,
            plots=OPERABILITY.plot_functions(),
        )

    @_api()
    def scatter(self, *, dataset: str | None = None, **params: Any) -> Result:
        """The Hs x Tz (or Tp) scatter diagram, with limit curves (RP-H103 8.3, docs/methods.md 4).

        The parameters of :data:`wxops.operability.analyses.SCATTER` (those of
        ``wxops scatter``: ``period``, ``by``, ``hs_step``, ``t_step``, ``sectors``,
        ``heading_deg``, ``values``, ``limit``, ``gamma``). ``.table``: the rows of
        ``wxops scatter --format csv``; ``.raw``: the diagram as ``--format json`` gives it.
        """
        from wxops.operability.analyses import SCATTER

        df, _checked, kernel = self._declared(SCATTER, params, dataset)
        data, rows = SCATTER.run(df, site=self.name, **kernel)
        return Result("scatter", f"scatter diagram at {self.name}", rows, df, raw=data)

    # -- activities -----------------------------------------------------------------------
    def _plan(
        self,
        spec: Any,
        network: str | Path,
        given: dict[str, Any],
        dataset: str | None,
        also: tuple[str, ...] = ("network",),
    ) -> tuple[Any, dict[str, Any], dict[str, Any]]:
        """``(series, checked parameters, the kernel's keywords)`` of a declared campaign
        analysis, the plan file loaded into ``network`` (a Network or a Fleet)."""
        from wxops.activities.campaign import load_plan

        if isinstance(given.get("alpha"), int | float) and not isinstance(given["alpha"], bool):
            given["alpha"] = str(given["alpha"])  # a factor as --alpha takes it (0.8)
        if isinstance(given.get("compare"), Path):  # a plan file as the network is: a path
            given["compare"] = str(given["compare"])
        # the API also takes the start times themselves (a DatetimeIndex), not only their words
        times = given.pop("starts") if not isinstance(given.get("starts", ""), str) else None
        df, checked, kernel = self._declared(spec, given, dataset, also)
        if times is not None:
            checked["starts"] = kernel["starts"] = times
        kernel["network"] = load_plan(network)
        return df, checked, kernel

    @_api()
    def simulate(
        self,
        network: str | Path,
        *,
        dataset: str | None = None,
        per_activity: bool = False,
        **params: Any,
    ) -> Result:
        """Simulate an activity network or a fleet file from every start (RP-H103 8.5.3;
        docs/methods.md 6, 9), as ``wxops simulate``.

        The parameters of :data:`wxops.activities.analyses.SIMULATE` (those of ``wxops
        simulate``: ``starts`` (``daily``, ``hourly`` or dates), ``by``, ``deadline_h``,
        ``alpha`` (a factor or an alpha table), ``standard``, ``perturb``, ``schedule``,
        ``start_months``, ``max_gap_h``, ``gaps``); ``per_activity`` keeps every activity's
        times in ``.raw``. ``.table`` is the per-period summary (P10/P50/P90 of duration and
        waiting; a fleet's also cost, fuel and CO2), ``.data`` the per-start frame, ``.raw``
        the result (:class:`~wxops.activities.simulate.SimulationResult` or a fleet's
        :class:`~wxops.activities.fleet.result.FleetResult`).
        """
        from wxops.activities.analyses import SIMULATE
        from wxops.activities.campaign import (
            fleet_plan,
            plan_deadline,
            plan_starts,
            run_plan,
            simulation_summary,
        )

        also = ("network", "per_activity")
        df, checked, kernel = self._plan(SIMULATE, network, params, dataset, also)
        plan, by = kernel["network"], checked["by"]
        st = plan_starts(df.index, checked["starts"], checked["start_months"], checked["schedule"])
        run = {k: kernel[k] for k in ("alpha", "max_gap_h", "standard", "gaps")}
        keep = per_activity or checked["schedule"] is not None  # a schedule needs the activities
        result = run_plan(df, plan, starts=st, per_activity=keep, **run)
        import pandas as pd

        deadline_h = plan_deadline(plan, checked["deadline_h"])
        out = simulation_summary(result, by=by, deadline_h=deadline_h, with_exceedance=False)
        table = pd.DataFrame(out["by_period"])
        meta: dict[str, Any] = {
            "by": by,
            "network": plan.name,
            "warnings": out["censoring_warnings"],
        }
        if checked["schedule"] is not None:
            from wxops.activities.aggregate import schedule

            meta["schedule"] = schedule(result, checked["schedule"])
        if fleet_plan(plan):
            return Result(
                "simulation",
                f"{plan.name} at {self.name}",
                table,
                result.per_start(),
                meta=meta,
                raw=result,
            )
        table = self._bands(df, result, by, table)
        if kernel["perturb"] is not None:
            from wxops.activities.campaign import SPREAD_COLUMNS, spread

            s = spread(df, plan, kernel["perturb"], starts=st, by=by, **run)
            table = table.merge(s[SPREAD_COLUMNS], on="period", how="left")
        return Result(
            "simulation",
            f"{plan.name} at {self.name}",
            table,
            _per_start(result),
            meta=meta,
            raw=result,
            plots={"percentiles": _percentiles_plot, "exceedance": _exceedance_plot},
        )

    def _bands(self, df: Any, result: Any, by: str, table: Any) -> Any:
        """A synthetic record's P50/P90 with their band across blocks (as the CLI shows them)."""
        if df.attrs.get("kind") != "synthetic":
            return table
        from wxops.commands.synth import campaign_bands

        store = self.study._store()
        try:
            return campaign_bands(store, df, result, by, table)
        finally:
            store.close()

    @_api()
    def campaign(self, network: str | Path, *, dataset: str | None = None, **params: Any) -> Result:
        """Start periods of a campaign ranked best first (docs/methods.md 6, 9), as
        ``wxops campaign``: the parameters of :data:`wxops.activities.analyses.CAMPAIGN`
        (``by``, ``starts``, ``alpha``, ``standard``, ``perturb``, ``rank_by``, ``compare``,
        ``start_months``, ``max_gap_h``, ``gaps``). A network ranks by P50 then P90
        (``rank_by="p90"``: P90 first), a fleet file by any of ``RANK_BY`` (``cost_p50``, ...).
        ``.table``: the ranking (with ``compare="B.toml"``: the paired comparison A - B);
        ``.raw``: the simulation result (the comparison's JSON object)."""
        from wxops.activities.analyses import CAMPAIGN
        from wxops.activities.campaign import (
            SPREAD_COLUMNS,
            check_compare,
            check_ranking,
            compare_plans,
            fleet_plan,
            load_plan,
            plan_starts,
            rank_plan,
            run_plan,
            spread,
        )

        df, checked, kernel = self._plan(CAMPAIGN, network, params, dataset)
        plan, by, rank_by, spec = (
            kernel["network"],
            checked["by"],
            checked["rank_by"],
            kernel["perturb"],
        )
        st = plan_starts(df.index, checked["starts"], checked["start_months"])
        run = {k: kernel[k] for k in ("alpha", "max_gap_h", "standard", "gaps")}
        if checked["compare"] is not None:
            check_compare(perturb=spec, rank_by=rank_by)
            out = compare_plans(
                df, plan, load_plan(checked["compare"]), starts=st, by=by, site=self.name, **run
            )
            title = f"{out['a']} against {out['b']} at {self.name}: paired differences A - B"
            meta = {"by": by, "warnings": out["censoring_warnings"]}
            return Result("comparison", title, out["comparison"], df, meta=meta, raw=out)
        check_ranking(plan, perturb=spec, rank_by=rank_by)
        result = run_plan(df, plan, starts=st, **run)
        ranked = rank_plan(result, by=by, rank_by=rank_by)
        if not fleet_plan(plan):  # a network's: as the CLI shows it
            ranked = self._bands(df, result, by, ranked)
            if spec is not None:
                s = spread(df, plan, spec, starts=st, by=by, **run)
                ranked = ranked.merge(s[SPREAD_COLUMNS], on="period", how="left")
        return Result(
            "campaign",
            f"{plan.name} at {self.name}: start periods ranked by {rank_by}",
            ranked,
            df,
            meta={"by": by, "rank_by": rank_by, "warnings": result.censoring_warnings(by)},
            raw=result,
        )

    def decide(self, network: str | Path, **options: Any) -> Result:
        """A network with its start decisions taken on forecasts (docs/methods.md 13).

        ``forecasts="synthetic"`` with ``error="s0=0.15,s1=0.05,rho=0.8"``, or a forecast
        dataset's name; ``realisations``, ``alpha``/``p_accept``, ``sweep="alpha=0.6:1.0:0.05"``
        and the rest as :func:`wxops.api.decide.decide_site`. ``.table``: per period the decided
        and perfect-foresight P50/P90, paired differences and exceedance probability.
        """
        from wxops.api.decide import decide_site

        return decide_site(self, network, **options)

    # -- forecasts: go/no-go, verification (docs/methods.md 11) ----------------------------
    @_api()
    def gonogo(self, operation: str | Path, **params: Any) -> Result:
        """GO / NO-GO for ``operation`` (a TOML file) on the site's forecast, as ``wxops gonogo``.

        The keywords are :data:`~wxops.activities.gonogo.analyses.GONOGO`'s (``issued``,
        ``start``, ``now``, ``max_age_h``, ``dataset``). ``.meta``: the decision as the CLI's
        JSON; ``.table``: every candidate start (an ensemble's; else empty); ``.raw``: the
        :class:`~wxops.activities.gonogo.decision.GoNoGo`.
        """
        import pandas as pd

        from wxops.activities.gonogo.analyses import GONOGO
        from wxops.activities.gonogo.operation import load_operation
        from wxops.output import to_jsonable

        _checked, kernel = self._checked(GONOGO, params)
        op = load_operation(operation)
        store = self.study._store()
        try:
            res = GONOGO.run(store, self.name, op, **kernel)
        finally:
            store.close()
        d = to_jsonable(res.to_dict())
        table = res.candidates if res.candidates is not None else pd.DataFrame()
        return Result("gonogo", f"{d['operation']} at {self.name}: {d['decision']}", table,
                      meta=d, raw=res)  # fmt: skip

    @_api()
    def verify(self, operation: str | Path, **params: Any) -> Result:
        """Every archived forecast issue replayed against the truth, as ``wxops verify``.

        The keywords are :data:`~wxops.activities.gonogo.analyses.VERIFY`'s (``truth_dataset``
        required; ``alpha`` / ``p_accept``: the values swept). ``.table``: the trade-off curve
        (the CLI's CSV); ``.meta``: the rest of the CLI's JSON; ``.data``: the per-issue frame.
        """
        import pandas as pd

        from wxops.activities.gonogo.analyses import VERIFY
        from wxops.activities.gonogo.operation import load_operation
        from wxops.output import to_jsonable

        _checked, kernel = self._checked(VERIFY, params)
        op = load_operation(operation)
        store = self.study._store()
        try:
            res = VERIFY.run(store, self.name, op, **kernel)
        finally:
            store.close()
        d = to_jsonable(res.to_dict())
        curve = pd.DataFrame(d.pop("curve"))
        title = f"{res.operation} at {self.name}: forecast {res.forecast_dataset!r} verified"
        return Result("verify", title, curve, res.issues, meta=d, raw=res)

    # -- data ------------------------------------------------------------------------------
    @_api()
    def splice(self, **params: Any) -> Result:
        """Store dataset ``name``: ``primary`` completed from ``fill``, as ``wxops splice``.

        The keywords are :data:`~wxops.weather.analyses.SPLICE`'s (``variables``: names, a
        list or comma-separated). ``.table``: per variable the steps from each source and the
        agreement on the overlap; ``.meta``: the rest of the CLI's JSON (warnings among it).
        """
        from wxops.weather.analyses import SPLICE

        if isinstance(params.get("variables"), list | tuple):
            params["variables"] = ",".join(params["variables"])
        _checked, kernel = self._checked(SPLICE, params)
        store = self.study._store(write=True)
        try:
            res = SPLICE.run(store, self.name, **kernel)
        finally:
            store.close()
        self._cache.clear()  # a new dataset: the series cached by dataset=None may change
        meta = {"site": res.site, "dataset": res.name, "kind": res.kind, "primary": res.primary,
                "fill": res.fill, "n_steps": res.n_steps, "warnings": res.warnings}  # fmt: skip
        title = f"{res.name} at {self.name}: {res.primary!r} completed from {res.fill!r}"
        return Result("splice", title, res.table, meta=meta, raw=res)

    # -- tides (METHODS 15, docs/tides.md) -------------------------------------------------
    def tide_fit(
        self,
        *,
        variable: str = "water_level",
        dataset: str | None = None,
        datum: str | None = None,
        lat: float | None = None,
        save: bool = True,
    ) -> Result:
        """Fit tidal constituents with UTide (as ``wxops tide fit``); stored unless ``save=False``.

        ``.table``: the constituents (amplitude [m], Greenwich phase [deg], 95 % intervals);
        ``.raw``: the :class:`~wxops.weather.tide.harmonics.TideFit`; ``.data``: the record with
        the predicted ``tide``; ``.plot()``: the record and its prediction.
        """
        from wxops.weather.tide.predict import predict_tide
        from wxops.weather.tide.store import fit_site

        store = self.study._store(write=save)
        try:
            fit = fit_site(
                store,
                self.name,
                variable=variable,
                dataset=dataset,
                datum=datum,
                lat=lat,
                save=save,
            )
            rec = store.series(self.name, [variable], dataset=dataset)
        finally:
            store.close()
        self._cache.clear()  # the record gained its tide and surge
        data = rec.assign(tide=predict_tide(fit, rec.index))
        return Result(
            "tide_fit",
            f"tidal constituents at {self.name}",
            fit.constituents.drop(columns=["lind"]),
            data,
            meta=fit.record(),
            raw=fit,
            plots={"prediction": _tide_plot},
        )

    def tide_predict(self, start: Any, end: Any, *, step_min: float = 60.0) -> Result:
        """The tide predicted from the site's stored constituents (as ``wxops tide predict``)."""
        from wxops.weather.tide.predict import prediction_times, tide_frame

        fit = self._tide_fit()
        table = tide_frame(fit, prediction_times(start, end, step_min))[["tide"]]
        return Result(
            "tide_predict",
            f"predicted tide at {self.name}",
            table,
            table,
            meta={"fit_id": fit.fit_id, "datum": fit.datum},
            raw=fit,
            plots={"prediction": _tide_plot},
        )

    def tide_windows(
        self,
        criterion: str,
        start: Any,
        end: Any,
        *,
        duration_h: float = 0.0,
        tz: str = "UTC",
        step_min: float = 10.0,
    ) -> Result:
        """Tidal windows of the predicted tide per day (as ``wxops tide windows``)."""
        from wxops.weather.tide.predict import prediction_times, tide_frame
        from wxops.weather.tide.windows import tidal_windows

        fit = self._tide_fit()
        pred = tide_frame(fit, prediction_times(start, end, step_min))
        table = tidal_windows(pred, criterion, duration_h, tz=tz)
        return Result(
            "tide_windows",
            f"tidal windows at {self.name}: {criterion} for >= {duration_h:g} h",
            table,
            pred,
            meta={"criterion": criterion, "duration_h": duration_h, "tz": tz, "fit_id": fit.fit_id},
            raw=fit,
            plots={"prediction": _tide_plot},
        )

    def _tide_fit(self) -> Any:
        from wxops.weather.tide.store import load_fit

        store = self.study._store(write=True)  # the tide tables are made on first use
        try:
            return load_fit(store, self.name)
        finally:
            store.close()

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
