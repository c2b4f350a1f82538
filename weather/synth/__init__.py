"""Synthetic long records (docs/methods.md 14; RP-H103 8.5.1.3): a seasonal, multivariate
generator fitted to a site's record, its simulation and its Monte Carlo check."""

from wxops.weather.synth.marginal import SeasonalMarginal, fit_marginal
from wxops.weather.synth.model import DEFAULT_VARIABLES, SynthModel, fit_model
from wxops.weather.synth.var import VarFit, VarSimulator, fit_var

__all__ = [
    "SeasonalMarginal",
    "fit_marginal",
    "SynthModel",
    "fit_model",
    "DEFAULT_VARIABLES",
    "VarFit",
    "VarSimulator",
    "fit_var",
]
