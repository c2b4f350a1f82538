"""Operability: wave spectra, limiting-Hs tables, response limits, scatter diagrams.

RP-H103 2.2.6-2.2.8, 4.3, 8.2.2, 9.5.2 and Tables 8-1/8-2, as METHODS 4-5 define them.

* :mod:`operability.spectra` - PM/JONSWAP spectra, moments, period relations,
  largest-wave statistics, the Tz range of 4.3.2.1, cos^n spreading.
* :mod:`operability.limits` - :class:`LimitTable` and its evaluation on a series
  (conventions for strictness, period conversion and direction documented there).
"""

from __future__ import annotations

from operability.limits import (
    LimitTable,
    combine,
    limit_variables,
    load_limit_table,
    period_source,
    table_workable,
    workable_with_note,
)

__all__ = [
    "LimitTable",
    "combine",
    "limit_variables",
    "load_limit_table",
    "period_source",
    "table_workable",
    "workable_with_note",
]
