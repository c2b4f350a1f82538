"""Tide predicted from stored constituents: a vectorised harmonic sum equal to ``utide.reconstruct``.

METHODS 15 / docs/tides.md. The level at time ``t`` is

    h(t) = Z0 + sum_k f_k(t) A_k cos(2 pi (V_k(t) + u_k(t)) - g_k)

with the amplitudes ``A_k`` and Greenwich phase lags ``g_k`` of the fit, the astronomical
arguments ``V_k(t)`` (Doodson numbers times the astronomical variables at ``t``, UTide's
``ut_astron``) and the nodal corrections ``f_k, u_k`` (UTide's ``FUV``). It is the sum
``utide.reconstruct`` computes; what differs is the cost: UTide evaluates the nodal
corrections of all 146 constituents at every time step, while ``f`` and ``u`` move only with the
lunar perigee (8.85 years) and node (18.61 years), so here they are evaluated by UTide every
:data:`NODAL_STEP_D` days and interpolated (cubic spline, then a fine linear grid; error below 1e-8 m), and the
arguments ``V`` are computed exactly (UTide's ``ut_astron``), for the constituents used only. Times are processed in
blocks (bounded memory). :func:`reconstruct_utide` is UTide's own call, for comparison.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.tide.harmonics import MIN_SNR, TideFit, datenum

if TYPE_CHECKING:
    from collections.abc import Iterator, Sequence

__all__ = [
    "constituent_angles",
    "predict_tide",
    "reconstruct_utide",
    "tide_frame",
    "NODAL_STEP_D",
    "prediction_times",
]

#: spacing of the nodal-correction nodes [d] (cubic spline: error ~1e-10 of f for 8.85-year terms)
NODAL_STEP_D = 10.0
#: spacing of the grid the nodal corrections are interpolated on linearly [d] (error ~1e-9 m)
GRID_STEP_D = 0.25
#: time steps per block of the harmonic sum
_BLOCK = 1 << 16


def _shallow_parts() -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """UTide's shallow-water constituents: index -> (component indices, coefficients)."""
    from utide.harmonics import ishallow, kshallow, nshallow, shallow

    out = {}
    for i0, n, k in zip(ishallow, nshallow, kshallow, strict=True):
        ik = i0 + np.arange(n)
        out[int(k)] = (np.asarray(shallow.iname[ik], dtype=int) - 1, np.asarray(shallow.coef[ik]))
    return out


def _argument_matrix(lind: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(D, c)`` with the astronomical arguments ``V = D @ astro + c`` [cycles] of ``lind``.

    UTide's FUV forms ``V`` of a shallow-water constituent as the sum of its components' ``V``
    times integer coefficients; the same sum of their Doodson rows gives one (nc, 6) matrix
    (equal up to whole cycles, which a cosine does not see).
    """
    from utide._ut_constants import ut_constants

    const = ut_constants.const
    doodson = np.nan_to_num(np.asarray(const.doodson, dtype=float))
    semi = np.nan_to_num(np.asarray(const.semi, dtype=float))
    parts = _shallow_parts()
    D = np.zeros((len(lind), doodson.shape[1]))
    c = np.zeros(len(lind))
    for row, k in enumerate(int(x) for x in lind):
        if k in parts:
            j, coef = parts[k]
            D[row] = coef @ doodson[j]
            c[row] = coef @ semi[j]
        else:
            D[row], c[row] = doodson[k], semi[k]
    return D, c


def _nodal_grid(t0: float, t1: float, fit: TideFit, lind: np.ndarray) -> tuple[float, np.ndarray]:
    """UTide's f and u [cycles] on a fine regular grid: ``(first node, values (ngrid, 2 nc))``.

    FUV is evaluated every :data:`NODAL_STEP_D` days, a cubic spline through those nodes is
    sampled every :data:`GRID_STEP_D` days, and the prediction interpolates that grid linearly
    (two gathers per time step instead of a spline evaluation).
    """
    from scipy.interpolate import CubicSpline
    from utide.harmonics import FUV

    lo = np.floor(t0 / NODAL_STEP_D) * NODAL_STEP_D - 2 * NODAL_STEP_D
    hi = np.ceil(t1 / NODAL_STEP_D) * NODAL_STEP_D + 2 * NODAL_STEP_D
    nodes = np.arange(lo, hi + NODAL_STEP_D / 2, NODAL_STEP_D)
    F, U, _ = FUV(nodes, fit.reftime, lind, fit.lat, [False, False, True, False])
    spline = CubicSpline(nodes, np.hstack([F, U]), axis=0)
    g0 = np.floor(t0 / GRID_STEP_D) * GRID_STEP_D - GRID_STEP_D
    grid = g0 + GRID_STEP_D * np.arange(int(np.ceil((t1 - g0) / GRID_STEP_D)) + 2)
    return float(g0), np.ascontiguousarray(spline(grid))


def _terms(
    fit: TideFit, t: np.ndarray, c: pd.DataFrame
) -> Iterator[tuple[slice, np.ndarray, np.ndarray]]:
    """Per block of times: ``(slice, 2 pi (V + u) - g [rad], f A [m])``, each (nb, nc)."""
    from utide.astronomy import ut_astron

    lind = c["lind"].to_numpy(dtype=int)
    amp = c["amplitude_m"].to_numpy(dtype=float)
    g = np.deg2rad(c["phase_deg"].to_numpy(dtype=float))
    D, c0 = _argument_matrix(lind)
    g0, grid = _nodal_grid(float(t.min()), float(t.max()), fit, lind)
    nc = len(lind)
    grid[:, :nc] *= amp  # f A [m]
    grid[:, nc:] *= 2 * np.pi  # u [rad]
    step = np.diff(grid, axis=0)
    Dt = np.ascontiguousarray(2 * np.pi * D.T)  # V [rad] = astro @ Dt + phase0
    phase0 = 2 * np.pi * c0 - g
    for a in range(0, len(t), _BLOCK):
        tb = t[a : a + _BLOCK]
        astro, _ = ut_astron(tb)
        x = (tb - g0) / GRID_STEP_D
        i = np.minimum(x.astype(np.int64), len(step) - 1)
        fu = grid[i]
        fu += (x - i)[:, None] * step[i]  # f A, then u, linearly between grid points
        arg = astro.T @ Dt
        arg += phase0
        arg += fu[:, nc:]
        yield slice(a, a + len(tb)), arg, np.ascontiguousarray(fu[:, :nc])


def constituent_angles(
    fit: TideFit, times: pd.DatetimeIndex | Sequence[Any], names: Sequence[str]
) -> tuple[np.ndarray, np.ndarray]:
    """Phase ``2 pi (V + u) - g`` [rad] and amplitude ``f A`` [m] of named constituents: (nt, k).

    Each constituent's contribution to the tide is ``f A cos(phase)``; two constituents are in
    phase when their phases are equal (modulo 2 pi).
    """
    c = fit.constituents.set_index("name")
    missing = [n for n in names if n not in c.index]
    if missing:
        raise DataError(
            f"the fit of {fit.site or 'this record'} has no {', '.join(missing)} (a longer record "
            f"resolves more constituents)"
        )
    c = c.loc[list(names)].reset_index()
    t = datenum(times)
    phase = np.zeros((len(t), len(names)))
    amp = np.zeros((len(t), len(names)))
    if len(t):
        for sl, arg, fa in _terms(fit, t, c):
            phase[sl], amp[sl] = arg, fa
    return phase, amp


def predict_tide(
    fit: TideFit,
    times: pd.DatetimeIndex | Sequence[Any],
    *,
    min_snr: float = MIN_SNR,
    constituents: Sequence[str] | None = None,
) -> np.ndarray:
    """The tide of a fit at ``times`` (UTC) [m above the fit's datum, mean level included].

    Parameters
    ----------
    fit : the constituents (stored or just fitted).
    times : any times, past or future.
    min_snr : constituents with a smaller signal-to-noise ratio are left out (UTide's
        reconstruct default, 2); 0 sums them all.
    constituents : sum only these (by name), e.g. ``["M2", "S2"]``.

    Returns
    -------
    float64 array, one value per time.
    """
    t = datenum(times)
    out = np.full(t.shape, fit.mean, dtype=float)
    c = fit.used(min_snr)
    if constituents is not None:
        c = c[c["name"].isin(list(constituents))]
    if not len(t) or not len(c):
        return out
    for sl, arg, fa in _terms(fit, t, c):
        np.cos(arg, out=arg)
        arg *= fa
        out[sl] += arg.sum(axis=1)
    return out


def reconstruct_utide(
    fit: TideFit, times: pd.DatetimeIndex | Sequence[Any], *, min_snr: float = MIN_SNR
) -> np.ndarray:
    """UTide's own ``reconstruct`` from the fit's coefficients (the reference; slow on long spans)."""
    import utide

    r = utide.reconstruct(
        datenum(times), fit.coef(), verbose=False, min_SNR=min_snr, epoch="python"
    )
    return np.asarray(r["h"], dtype=float)


def prediction_times(start: Any, end: Any, step_min: float) -> pd.DatetimeIndex:
    """Regular UTC times from ``start`` to ``end`` (inclusive) every ``step_min`` minutes."""
    lo, hi = pd.Timestamp(start), pd.Timestamp(end)
    lo = lo.tz_localize("UTC") if lo.tz is None else lo.tz_convert("UTC")
    hi = hi.tz_localize("UTC") if hi.tz is None else hi.tz_convert("UTC")
    return pd.date_range(lo, hi, freq=pd.Timedelta(minutes=step_min), name="time")


def tide_frame(fit: TideFit, times: pd.DatetimeIndex, *, min_snr: float = MIN_SNR) -> pd.DataFrame:
    """The predicted tide as a frame (``tide``, and ``water_level`` equal to it: no surge known)."""
    h = predict_tide(fit, times, min_snr=min_snr)
    df = pd.DataFrame({"tide": h, "water_level": h}, index=pd.DatetimeIndex(times, name="time"))
    df.attrs = {"site": fit.site, "datum": fit.datum, "fit_id": fit.fit_id, "units": "m"}
    return df
