"""Water levels and tides (METHODS 15, docs/tides.md): harmonic analysis with UTide, prediction
from stored constituents, tidal windows and the spring-neap phase (RP-H103 8.3.2.11, 8.6.2).
"""

from __future__ import annotations

from wxops.weather.tide.harmonics import CONSTITUENT_COLUMNS, MIN_SNR, TideFit, datenum, fit_tide
from wxops.weather.tide.predict import predict_tide, prediction_times, reconstruct_utide, tide_frame

__all__ = [
    "CONSTITUENT_COLUMNS",
    "MIN_SNR",
    "TideFit",
    "datenum",
    "fit_tide",
    "predict_tide",
    "prediction_times",
    "reconstruct_utide",
    "tide_frame",
]
