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
from wxops.activities.starts import parse_months, schedule_header, schedule_starts, select_starts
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
