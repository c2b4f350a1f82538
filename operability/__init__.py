"""Operability: wave spectra, limiting-Hs tables, response limits, scatter diagrams.

RP-H103 2.2.6-2.2.8, 4.3, 8.2.2, 9.5.2 and Tables 8-1/8-2, as docs/methods.md 4-5 define them.

* :mod:`wxops.operability.spectra` - PM/JONSWAP spectra, moments, period relations,
  largest-wave statistics, the Tz range of 4.3.2.1, cos^n spreading.
* :mod:`wxops.operability.limits` - :class:`LimitTable` and its evaluation on a series
  (conventions for strictness ``hs < hs_max``, period conversion and direction
  documented there); :mod:`wxops.operability.limits_io` reads CSV/TOML tables.
* :mod:`wxops.operability.response` - ``Hs_max = X_max / X|Hs=1`` from an RAO (PM/JONSWAP)
  or a response-per-unit-Hs table (8.2.2 guidance).
* :mod:`wxops.operability.liftoff` - barge re-hit probability ``P(tau)`` and limits (9.5.2).
* :mod:`wxops.operability.slack_sling` - slack-sling limiting Hs, simplified method (4.3-4.4);
  :mod:`wxops.operability.slack_sling_io` reads the object description.
* :mod:`wxops.operability.scatter` - Hs x Tz/Tp scatter diagrams by month/season/year and
  direction sector; :mod:`wxops.operability.scatter_summary` adds limit curves.
* :mod:`wxops.operability.operability` - operability/downtime from the series and from the
  scatter diagram side by side, and the Table 8-2 form.

Nothing is imported with the package (``wxops --help`` reads the declarations of
:mod:`wxops.operability.analyses` cheaply); import the modules by name.
"""
