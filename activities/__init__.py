"""Activity networks simulated against a weather record for every start date (RP-H103 8.5.3).

A planner's operation (load-out, transit, lift, set-down, return; or 60
repeated foundation installs) is a network of activities with durations,
contingencies, weather limits and predecessors, read from TOML
(:func:`load_network`). :func:`~wxops.activities.simulate.simulate` scans the record from every start of
interest with the discrete rules of docs/methods.md 6 (continuous activities need a
window of ``T_R = T_POP + T_C``; interruptible ones accumulate workable
steps; calendars, back-to-back groups, maximum waits and restarts of docs/methods.md 8;
a start that meets unknown weather is censored ``gap``, docs/methods.md 6), vectorised
over all starts; :func:`summarise`, :func:`activity_summary`, :func:`schedule` and
:func:`rank_campaign` give P10/P50/P90 of duration and waiting on weather per
start month or week. Forecast uncertainty: an alpha factor on the start
decision (``alpha=``), or Monte Carlo error on Hs (:func:`perturbed_spread`).

Example
-------
>>> net = load_network("data/examples/network_module_lift.toml")   # doctest: +SKIP
>>> res = simulate(store.series("nora10"), net, starts=select_starts(idx, months="Apr-Sep"))  # doctest: +SKIP
>>> summarise(res, by="month")                                       # doctest: +SKIP
"""

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below load with their first use (the specs stay light)
    from wxops.activities.aggregate import (
        activity_summary,
        exceedance,
        rank_campaign,
        schedule,
        summarise,
        summary_dict,
    )
    from wxops.activities.calendar import Calendar, months_without_window, permitted
    from wxops.activities.masks import Condition, StepMasks, workable
    from wxops.activities.network import Activity, Limit, Network, load_network, parse_network
    from wxops.activities.perturb import PerturbSpec, parse_perturb, perturbed_spread
    from wxops.activities.simulate import SimulationResult
    from wxops.activities.starts import (
        parse_months,
        schedule_header,
        schedule_starts,
        select_starts,
    )
    from wxops.activities.template import TEMPLATE

#: name -> the module defining it: imported on first use, so that importing
#: ``wxops.activities.analyses`` (the CLI's options) loads no numpy or pandas. The
#: simulation is ``wxops.activities.simulate.simulate`` (its module's name is its own)
_HOME = {
    "activity_summary": "wxops.activities.aggregate",
    "exceedance": "wxops.activities.aggregate",
    "rank_campaign": "wxops.activities.aggregate",
    "schedule": "wxops.activities.aggregate",
    "summarise": "wxops.activities.aggregate",
    "summary_dict": "wxops.activities.aggregate",
    "Calendar": "wxops.activities.calendar",
    "months_without_window": "wxops.activities.calendar",
    "permitted": "wxops.activities.calendar",
    "Condition": "wxops.activities.masks",
    "StepMasks": "wxops.activities.masks",
    "workable": "wxops.activities.masks",
    "Activity": "wxops.activities.network",
    "Limit": "wxops.activities.network",
    "Network": "wxops.activities.network",
    "load_network": "wxops.activities.network",
    "parse_network": "wxops.activities.network",
    "PerturbSpec": "wxops.activities.perturb",
    "parse_perturb": "wxops.activities.perturb",
    "perturbed_spread": "wxops.activities.perturb",
    "SimulationResult": "wxops.activities.simulate",
    "parse_months": "wxops.activities.starts",
    "schedule_header": "wxops.activities.starts",
    "schedule_starts": "wxops.activities.starts",
    "select_starts": "wxops.activities.starts",
    "TEMPLATE": "wxops.activities.template",
}


def __getattr__(name: str) -> Any:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOME[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOME])


__all__ = [
    "Activity",
    "Limit",
    "Network",
    "load_network",
    "parse_network",
    "TEMPLATE",
    "Condition",
    "StepMasks",
    "workable",
    "SimulationResult",
    "select_starts",
    "parse_months",
    "summarise",
    "exceedance",
    "rank_campaign",
    "summary_dict",
    "activity_summary",
    "schedule",
    "schedule_starts",
    "schedule_header",
    "Calendar",
    "permitted",
    "months_without_window",
    "PerturbSpec",
    "parse_perturb",
    "perturbed_spread",
]
