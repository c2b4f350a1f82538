"""A campaign plan (an activity network or a fleet file) run, ranked and compared (RP-H103 8.5.3).

What ``wxops simulate`` / ``wxops campaign``, ``Site.simulate()`` / ``Site.campaign()`` and
``wxops grid simulate`` share, whether the plan is a network (docs/methods.md 6, 8) or a
fleet file with ``[[vessel]]`` tables (docs/methods.md 9): reading the alpha option, running
the plan from the chosen starts, the per-period table, the ranking of start periods and the
paired comparison of two plans. The kernels of :data:`wxops.activities.analyses.SIMULATE` and
:data:`~wxops.activities.analyses.CAMPAIGN` are here; the faces add only their views.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads with the run (`wxops --help` imports the specs only)
    import pandas as pd

    from wxops.activities.fleet.model import Fleet
    from wxops.activities.network import Network
    from wxops.activities.perturb import PerturbSpec

__all__ = [
    "SPREAD_COLUMNS",
    "campaign_table",
    "check_compare",
    "check_ranking",
    "check_standard",
    "compare_plans",
    "fleet_plan",
    "load_plan",
    "parse_alpha",
    "perturbation",
    "plan_deadline",
    "plan_starts",
    "rank_plan",
    "ranking_summary",
    "refuse_for_fleets",
    "run_plan",
    "simulation_summary",
    "simulation_table",
    "spread",
]

#: the perturbed spread a ranking (and ``Site.simulate(perturb=...)``'s table) shows beside
#: each period: P10/P90 across realisations of its P50 and P90 duration [h]
SPREAD_COLUMNS = ["period", "p50_h_p10", "p50_h_p90", "p90_h_p10", "p90_h_p90"]


def parse_alpha(text: str | None) -> Any:
    """``--alpha``: a factor in (0, 1] (``"0.8"``) or an alpha table (``os-h101-4-1``, a file).

    Returns None, the factor (float) or the loaded
    :class:`~wxops.weather.alpha.AlphaTable` (RP-H103 8.5.3.6: OP_WF = alpha * OP_LIM).
    Raises InputError for a factor outside (0, 1] or a table that does not exist.
    """
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        from wxops.weather.alpha import load_alpha_table

        return load_alpha_table(text)
    if not 0 < value <= 1:
        raise InputError(f"--alpha {text}: a factor must be in (0, 1] (OP_WF = alpha * OP_LIM)")
    return value


def check_standard(standard: str | None) -> str | None:
    """An unknown ``--standard`` is an error even when no alpha table uses it (ConfigError)."""
    if standard is not None:
        from wxops.weather.alpha import get_standard

        get_standard(standard)
    return standard


def load_plan(path: str | Path) -> Network | Fleet:
    """A fleet file (``[[vessel]]`` tables) as a Fleet, any other TOML file as a Network."""
    from wxops.activities.fleet.io import load_network_or_fleet

    return load_network_or_fleet(path)


def fleet_plan(plan: Any) -> bool:
    """True when ``plan`` is a fleet (docs/methods.md 9), False for an activity network."""
    from wxops.activities.fleet.model import Fleet

    return isinstance(plan, Fleet)


def refuse_for_fleets(**given: Any) -> None:
    """Options of network simulations that a fleet run does not take: one clear error."""
    bad = [f"--{k.replace('_', '-')}" for k, v in given.items() if v]
    if bad:
        raise InputError(f"{', '.join(bad)}: not available for fleet files ([[vessel]] tables) yet")


def plan_deadline(plan: Any, deadline_h: float | None) -> float | None:
    """The deadline [h]: the plan file's own ``deadline_h`` overrides the option (docs/methods.md 8)."""
    return plan.deadline_h if plan.deadline_h is not None else deadline_h


def plan_starts(
    index: pd.Index,
    starts: str | Any = "daily",
    start_months: str | None = None,
    schedule: str | None = None,
) -> pd.DatetimeIndex:
    """The start times: ``schedule`` (``[YYYY-]MM-DD``: one per record year) replaces
    ``starts`` (``daily``, ``hourly``, dates; or the times themselves) and ``start_months``."""
    from wxops.activities.starts import schedule_starts, select_starts

    times = cast("pd.DatetimeIndex", index)  # a series' index: regular UTC times
    if schedule is not None:
        return schedule_starts(times, schedule)
    if not isinstance(starts, str):  # the API's own start times
        return starts
    return select_starts(times, starts, start_months)


def run_plan(
    series: pd.DataFrame,
    plan: Any,
    *,
    starts: pd.DatetimeIndex,
    alpha: Any = None,
    max_gap_h: float = 6.0,
    standard: str | None = None,
    gaps: str = "censor",
    per_activity: bool = False,
) -> Any:
    """The plan simulated from every start: a network's
    :class:`~wxops.activities.simulate.SimulationResult` or a fleet's
    :class:`~wxops.activities.fleet.result.FleetResult` (the same keywords and meaning)."""
    run: dict[str, Any] = dict(
        starts=starts,
        alpha=alpha,
        max_gap_h=max_gap_h,
        standard=standard,
        gaps=gaps,
        per_activity=per_activity,
    )
    if fleet_plan(plan):
        from wxops.activities.fleet.simulate import simulate_fleet

        return simulate_fleet(series, plan, **run)
    from wxops.activities.simulate import simulate

    return simulate(series, plan, **run)


def spread(
    series: pd.DataFrame,
    plan: Any,
    spec: PerturbSpec,
    *,
    starts: pd.DatetimeIndex,
    by: str,
    alpha: Any = None,
    max_gap_h: float = 6.0,
    standard: str | None = None,
    gaps: str = "censor",
    progress: Callable[[Iterable[int]], Iterable[int]] | None = None,
) -> pd.DataFrame:
    """``perturb``: the network's run repeated on the record plus Hs error, per period the
    P10/P50/P90 across realisations (:func:`wxops.activities.perturb.perturbed_spread`)."""
    from wxops.activities.perturb import perturbed_spread

    if fleet_plan(plan):
        refuse_for_fleets(perturb=True)
    return perturbed_spread(
        series,
        plan,
        spec,
        starts=starts,
        by=by,
        alpha=alpha,
        max_gap_h=max_gap_h,
        standard=standard,
        gaps=gaps,
        progress=progress,
    )


def perturbation(spec: PerturbSpec) -> dict[str, Any]:
    """The perturbation's words in a JSON object: Hs error N(bias_m, sd_m) [m], n, seed."""
    return {"sd_m": spec.sd_m, "bias_m": spec.bias_m, "n": spec.n, "seed": spec.seed}


def simulation_summary(
    result: Any,
    *,
    by: str = "month",
    deadline_h: float | None = None,
    site: str | None = None,
    with_exceedance: bool = True,
) -> dict[str, Any]:
    """The JSON object of ``wxops simulate``: counts, ``by_period`` (P10/P50/P90 of duration
    and waiting [h]; a fleet's also cost, fuel and CO2) and the censoring warnings."""
    from wxops.activities.fleet.result import FleetResult

    if isinstance(result, FleetResult):
        from wxops.activities.fleet.summaries import summary_json

        out = summary_json(result, by=by, deadline_h=deadline_h, site=site)
        if deadline_h is not None:
            out["deadline_h"] = float(deadline_h)
        return out
    from wxops.activities.aggregate import summary_dict

    return summary_dict(
        result, by=by, deadline_h=deadline_h, site=site, with_exceedance=with_exceedance
    )


def simulation_table(
    frame: pd.DataFrame,
    *,
    network: Any,
    by: str = "month",
    deadline_h: float | None = None,
    perturb: PerturbSpec | None = None,
    **run: Any,
) -> pd.DataFrame:
    """SIMULATE's kernel: one row per start period of :func:`simulation_summary`'s
    ``by_period`` (with ``perturb``, the :data:`SPREAD_COLUMNS` beside it).

    ``network`` is the loaded plan; ``run`` takes ``starts``, ``start_months``, ``schedule``
    (:func:`plan_starts`) and the keywords of :func:`run_plan`.
    """
    import pandas as pd

    st = plan_starts(
        frame.index,
        run.pop("starts", "daily"),
        run.pop("start_months", None),
        run.pop("schedule", None),
    )
    res = run_plan(frame, network, starts=st, **run)
    out = simulation_summary(res, by=by, deadline_h=plan_deadline(network, deadline_h))
    table = pd.DataFrame(out["by_period"])
    return _with_spread(table, frame, network, perturb, st, by, run)


def _with_spread(table, frame, plan, perturb, starts, by, run):
    if perturb is None:
        return table
    run = {k: v for k, v in run.items() if k != "per_activity"}
    s = spread(frame, plan, perturb, starts=starts, by=by, **run)
    return table.merge(s[SPREAD_COLUMNS], on="period", how="left")


def rank_plan(result: Any, *, by: str = "month", rank_by: str = "p50") -> pd.DataFrame:
    """Start periods ranked best first: a network by P50 then P90 duration (``p90``: P90
    first); a fleet by any of ``RANK_BY`` (``cost_p50``: P50 cost first, ...)."""
    from wxops.activities.fleet.result import FleetResult

    if isinstance(result, FleetResult):
        from wxops.activities.fleet.summaries import rank_fleet

        return rank_fleet(result, by=by, rank_by=rank_by)
    from wxops.activities.aggregate import rank_campaign

    return rank_campaign(result, by=by, rank_by=rank_by)


def ranking_summary(
    result: Any, ranked: pd.DataFrame, *, site: str | None, by: str, rank_by: str
) -> dict[str, Any]:
    """The JSON object of ``wxops campaign``: the plan, its counts and ``ranking``."""
    from wxops.activities.fleet.result import FleetResult

    if isinstance(result, FleetResult):
        return {
            "fleet": result.fleet,
            "site": site,
            "currency": result.currency,
            "n_starts": result.n_starts,
            "n_censored": result.n_censored,
            "n_censored_end": result.n_censored_end,
            "n_censored_gap": result.n_censored_gap,
            "base_duration_h": result.base_h,
            "base_cost": result.base_cost,
            "by": by,
            "rank_by": rank_by,
            "censoring_warnings": result.censoring_warnings(by),
            "ranking": ranked,
        }
    out = {
        "network": result.network,
        "site": site,
        "method": result.method,
        "gaps": result.gaps,
        "n_starts": result.n_starts,
        **result.censored_counts(),
        "base_duration_h": result.base_h,
        "by": by,
        "censoring_warnings": result.censoring_warnings(by),
        "ranking": ranked,
    }
    if result.notes:
        out["notes"] = list(result.notes)
    return out


def campaign_table(
    frame: pd.DataFrame,
    *,
    network: Any,
    by: str = "month",
    rank_by: str = "p50",
    perturb: PerturbSpec | None = None,
    compare: str | None = None,
    **run: Any,
) -> pd.DataFrame:
    """CAMPAIGN's kernel: the start periods ranked (:func:`rank_plan`; with ``perturb`` the
    :data:`SPREAD_COLUMNS` beside them); with ``compare`` (a second plan's file) the paired
    comparison of :func:`compare_plans` instead."""
    st = plan_starts(frame.index, run.pop("starts", "daily"), run.pop("start_months", None))
    if compare is not None:
        check_compare(perturb=perturb, rank_by=rank_by)
        return compare_plans(frame, network, load_plan(compare), starts=st, by=by, **run)[
            "comparison"
        ]
    check_ranking(network, perturb=perturb, rank_by=rank_by)
    res = run_plan(frame, network, starts=st, **run)
    return _with_spread(
        rank_plan(res, by=by, rank_by=rank_by), frame, network, perturb, st, by, run
    )


def check_compare(*, perturb: Any, rank_by: str) -> None:
    """What a paired comparison does not take: ``--perturb``, a ranking word."""
    refuse_for_fleets(perturb=perturb)
    if rank_by != "p50":
        raise InputError("--rank-by: not used with --compare (the comparison is paired)")


def check_ranking(plan: Any, *, perturb: Any, rank_by: str) -> None:
    """Before the run: a fleet takes no ``--perturb``, a network ranks by duration only."""
    if fleet_plan(plan):
        refuse_for_fleets(perturb=perturb)
    elif rank_by.startswith("cost"):
        raise InputError("--rank-by cost_*: for fleet files ([[vessel]] tables)")


def compare_plans(
    series: pd.DataFrame,
    a: Any,
    b: Any,
    *,
    starts: pd.DatetimeIndex,
    by: str = "month",
    site: str | None = None,
    **run: Any,
) -> dict[str, Any]:
    """Plan A against plan B start by start, on the same starts (docs/methods.md 9
    "Comparing two campaigns"; networks or fleets): the JSON object of ``wxops campaign
    --compare``, its ``comparison`` the per-period table of
    :func:`wxops.activities.compare.compare_paired` (differences A - B [h], shares)."""
    from wxops.activities.compare import compare_paired

    ra, rb = (run_plan(series, p, starts=starts, **run) for p in (a, b))
    n_paired = int((~ra.censored & ~rb.censored).sum())
    return {
        "a": ra.network,
        "b": rb.network,
        "site": site,
        "currency": getattr(ra, "currency", None),
        "by": by,
        "paired": True,
        "n_starts": ra.n_starts,
        "n_paired": n_paired,
        "n_censored_a": ra.n_censored,
        "n_censored_b": rb.n_censored,
        "censoring_warnings": {
            ra.network: ra.censoring_warnings(by),
            rb.network: rb.censoring_warnings(by),
        },
        "comparison": compare_paired(ra, rb, by=by),
    }
