"""Fit the error model of docs/methods.md 13 on an archive of forecasts against the truth.

``verify --fit-errors`` pairs every archived forecast value (the ensemble mean for an
ensemble: its common error) with the true value at its valid time and fits
:func:`~wxops.activities.decide.error_model.fit_errors` per variable on the archive's own
lead steps; ``rho`` is then restated per step of the truth record
(``rho_record = rho_archive ** (dt_record / dt_archive)``), so the synthetic forecasts of
``simulate --decide-on synthetic --error fitted`` draw on the record's grid.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from wxops.activities.decide.error_model import ErrorFit, fit_errors
from wxops.weather.errors import DataError

__all__ = ["fit_archive"]


def fit_archive(
    archive: pd.DataFrame, truth: pd.DataFrame, variable: str, truth_step_h: float
) -> tuple[ErrorFit, float]:
    """``(fit, archive step [h])`` of ``variable``: forecasts ``archive`` (long: ``issued``,
    ``time``, ``lead_h``, ``member``, variables) against ``truth`` (a UTC-indexed series).

    Raises
    ------
    DataError : the archive or the truth lacks the variable, or too few pairs.
    """
    if variable not in archive.columns or variable not in truth.columns:
        raise DataError(f"--fit-errors: {variable} is not in both the archive and the truth")
    a = archive[["issued", "time", "lead_h", variable]].dropna()
    a = a.groupby(["issued", "time", "lead_h"], as_index=False)[variable].mean()  # members
    if a.empty:
        raise DataError(f"--fit-errors: the archive holds no {variable} values")
    leads = np.sort(a["lead_h"].unique())
    steps = np.diff(leads)
    step_f = float(np.min(steps[steps > 0])) if (steps > 0).any() else float(truth_step_h)
    k = np.rint((a["lead_h"].to_numpy() - leads[0]) / step_f).astype(np.int64)
    iss_codes, _ = pd.factorize(a["issued"], sort=True)
    n_i, n_l = int(iss_codes.max()) + 1, int(k.max()) + 1
    f = np.full((n_i, n_l), np.nan)
    x = np.full((n_i, n_l), np.nan)
    f[iss_codes, k] = a[variable].to_numpy(dtype=float)
    tv = truth[variable]
    x[iss_codes, k] = tv.reindex(pd.DatetimeIndex(a["time"])).to_numpy(dtype=float)
    fit = fit_errors(f, x, step_f)
    rho = fit.model.rho ** (truth_step_h / step_f) if fit.model.rho > 0 else 0.0
    return replace(fit, model=replace(fit.model, rho=float(min(rho, 0.999)))), step_f
