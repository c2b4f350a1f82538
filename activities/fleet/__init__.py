"""Fleets (docs/methods.md 9): vessels, trips, feeders, states, cost, fuel and CO2.

:mod:`~wxops.activities.fleet.simulate` simulates a campaign for every start at once
(``simulate_fleet``, ``nominal``, ``timeline``); :mod:`~wxops.activities.fleet.io` reads a fleet
file into :mod:`~wxops.activities.fleet.model`'s objects; :mod:`~wxops.activities.fleet.kernel`
is the kernel, :mod:`~wxops.activities.fleet.result` its per-start result and
:mod:`~wxops.activities.fleet.summaries` the tables people read. Import names from the module
that defines them."""
