"""Activity networks simulated against a weather record for every start date (RP-H103 8.5.3).

A planner's operation (load-out, transit, lift, set-down, return; or 60
repeated foundation installs) is a network of activities with durations,
contingencies, weather limits and predecessors, read from TOML
(:func:`~wxops.activities.network.load_network`). :func:`~wxops.activities.simulate.simulate`
scans the record from every start of interest with the discrete rules of docs/methods.md 6 (continuous activities need a
window of ``T_R = T_POP + T_C``; interruptible ones accumulate workable
steps; calendars, back-to-back groups, maximum waits and restarts of docs/methods.md 8;
a start that meets unknown weather is censored ``gap``, docs/methods.md 6), vectorised
over all starts; the functions of :mod:`wxops.activities.aggregate` give P10/P50/P90 of duration and waiting on weather per
start month or week. Forecast uncertainty: an alpha factor on the start
decision (``alpha=``), or Monte Carlo error on Hs (:mod:`wxops.activities.perturb`).

The package imports nothing: each name is imported from the module that defines it.

Example
-------
>>> from wxops.activities.network import load_network           # doctest: +SKIP
>>> net = load_network("data/examples/network_module_lift.toml")   # doctest: +SKIP
>>> res = simulate(store.series("nora10"), net, starts=select_starts(idx, months="Apr-Sep"))  # doctest: +SKIP
>>> summarise(res, by="month")                                       # doctest: +SKIP
"""
