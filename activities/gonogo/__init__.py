"""Forecast go/no-go (RP-H103 8.1.2.3, 8.4, 8.6.4; docs/methods.md 7 and 11).

:mod:`~wxops.activities.gonogo.decision` decides (``decide``, ``GoNoGo``) from the per-limit
evaluation (:mod:`~wxops.activities.gonogo.evaluate`), the ensemble rule
(:mod:`~wxops.activities.gonogo.ensemble`) and the NRT check (:mod:`~wxops.activities.gonogo.nrt`);
:mod:`~wxops.activities.gonogo.store` decides on what the store holds. The operation files:
:mod:`~wxops.activities.gonogo.operation` reads them (``load_operation``) through their schema
(:mod:`~wxops.activities.gonogo.schema`) into the validated operation
(:mod:`~wxops.activities.gonogo.model`) and its steps (:mod:`~wxops.activities.gonogo.steps`).
Import names from the module that defines them."""
