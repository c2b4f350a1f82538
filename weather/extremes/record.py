"""Record length: its text and the RP-H103 8.3.4.1 warning (docs/methods.md 3).

Light on purpose (no numpy, no scipy): the series command and the report's data section use it
without loading the extreme-value fits. Used by :mod:`wxops.weather.extremes.analysis`.
"""

from __future__ import annotations

import warnings

from wxops.weather.errors import RecordLengthWarning

__all__ = ["record_length_warning", "years_text"]


def years_text(years: float) -> str:
    """``12.3 years``; below a year also the days (``0.08 years (31 days)``), never ``0.0``."""
    if years < 1:
        return f"{years:.2f} years ({years * 365.2425:.0f} days)"
    return f"{years:.1f} years"


def record_length_warning(years: float, what: str = "record") -> None:
    """Warn below 20 years, loudly below 5 (RP-H103 8.3.4.1, docs/methods.md 3)."""
    if years < 5:
        warnings.warn(
            f"{what.upper()} COVERS ONLY {years_text(years).upper()} OF DATA (< 5): RP-H103 "
            "asks for at least 5-10 years for planning and 20+ for climatic variability; "
            "these return values are extrapolation and must not be used for planning",
            RecordLengthWarning,
            stacklevel=3,
        )
    elif years < 20:
        warnings.warn(
            f"{what} covers {years_text(years)} of data (< 20): RP-H103 8.3.4 asks for at least "
            "20 (preferably 30+) years to cover climatic variability; return values are "
            "uncertain",
            RecordLengthWarning,
            stacklevel=3,
        )
