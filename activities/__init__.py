"""Activity networks simulated against a weather record for every start date (RP-H103 8.5.3).

A planner's operation (load-out, transit, lift, set-down, return; or 60
repeated foundation installs) is a network of activities with durations,
contingencies, weather limits and predecessors, read from TOML
(:func:`load_network`). :func:`simulate` scans the record from every start of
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

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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
    from wxops.activities.simulate import SimulationResult, simulate
    from wxops.activities.starts import (
        parse_months,
        schedule_header,
        schedule_starts,
        select_starts,
    )
    from wxops.activities.template import TEMPLATE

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
    "simulate",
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


#: name -> the module defining it: the package loads a module (numpy, pandas) only when a name
#: of it is asked for, so that importing a light submodule (the declared analyses that
#: ``wxops --help`` reads, :mod:`wxops.activities.gonogo.analyses`) stays light
_WHERE = {
    **dict.fromkeys(
        [
            "activity_summary",
            "exceedance",
            "rank_campaign",
            "schedule",
            "summarise",
            "summary_dict",
        ],
        "aggregate",
    ),
    **dict.fromkeys(["Calendar", "months_without_window", "permitted"], "calendar"),
    **dict.fromkeys(["Condition", "StepMasks", "workable"], "masks"),
    **dict.fromkeys(["Activity", "Limit", "Network", "load_network", "parse_network"], "network"),
    **dict.fromkeys(["PerturbSpec", "parse_perturb", "perturbed_spread"], "perturb"),
    **dict.fromkeys(["SimulationResult", "simulate"], "simulate"),
    **dict.fromkeys(
        ["parse_months", "schedule_header", "schedule_starts", "select_starts"], "starts"
    ),
    "TEMPLATE": "template",
}


class _Package(types.ModuleType):
    """This package, keeping its names for what they named when it imported them eagerly."""

    def __setattr__(self, name: str, value: Any) -> None:
        # importing a submodule binds it on the package; ``simulate`` is the function, not the
        # module (as when the package imported it), whichever is imported first
        if not (isinstance(value, types.ModuleType) and name in _WHERE):
            super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    globals()[name] = value  # looked up once
    return value
