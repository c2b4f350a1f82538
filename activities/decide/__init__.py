"""Campaigns decided on forecasts (docs/methods.md 13; RP-H103 8.4, 8.5.3.6, 8.6.4).

:func:`decide` simulates a network whose weather-limited activities start when a
forecast says GO (alpha rule, ensemble exceedance probability, or both) and then
run on the truth: exceedances abort or are counted, NO-GO decisions on workable
windows are lost opportunity. Forecasts are synthetic (:class:`SyntheticForecasts`,
the error model of :mod:`~wxops.activities.decide.error_model`) or archived.
"""

from wxops.activities.decide.error_model import ErrorFit, ErrorModel, fit_errors, parse_error
from wxops.activities.decide.forecasts import ForecastSet, SyntheticForecasts, issue_grid
from wxops.activities.decide.kernel import DecisionRule
from wxops.activities.decide.result import DECIDE_REASONS, DecideResult
from wxops.activities.decide.run import decide, prepare

__all__ = [
    "DECIDE_REASONS",
    "DecideResult",
    "DecisionRule",
    "ErrorFit",
    "ErrorModel",
    "ForecastSet",
    "SyntheticForecasts",
    "decide",
    "fit_errors",
    "issue_grid",
    "parse_error",
    "prepare",
]
