"""Harmonic analysis of a water level (or a current speed) with UTide, and the fitted constituents.

METHODS 15 / docs/tides.md: :func:`fit_tide` wraps ``utide.solve`` (ordinary least squares,
nodal corrections, Greenwich phases, linear 95 % intervals, no trend) with the constituents
UTide's ``auto`` selection keeps by the Rayleigh criterion for the record's length
(``Rayleigh_min = 1``: two constituents are both fitted only when the record spans at least
one period of their beat, e.g. 14.8 days for M2/S2, 182.6 days for K1/P1). Nothing is inferred
unless the user asks for it (``infer``). A :class:`TideFit` holds what a prediction needs
(amplitudes, phases, frequencies, the mean level, the reference time, the latitude) with the
intervals and the record it came from; :meth:`TideFit.coef` rebuilds UTide's coefficient
structure so that ``utide.reconstruct`` predicts from stored constituents.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError, InputError

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = [
    "TideFit",
    "fit_tide",
    "datenum",
    "CONSTITUENT_COLUMNS",
    "RAYLEIGH_MIN",
    "MIN_SNR",
    "UTIDE_OPTIONS",
]

#: UTide's Rayleigh criterion factor (1: the record must span one beat period of two constituents)
RAYLEIGH_MIN = 1.0
#: constituents a prediction uses: signal-to-noise ratio at least this (UTide's reconstruct default)
MIN_SNR = 2.0
#: how ``utide.solve`` is called (recorded with each fit)
UTIDE_OPTIONS: dict[str, Any] = {
    "method": "ols",
    "conf_int": "linear",
    "trend": False,
    "nodal": True,
    "phase": "Greenwich",
    "constit": "auto",
    "Rayleigh_min": RAYLEIGH_MIN,
    "white": False,
}
#: the constituents table of a fit, in this order
CONSTITUENT_COLUMNS = (
    "name",
    "frequency_cph",
    "period_h",
    "amplitude_m",
    "amplitude_ci_m",
    "phase_deg",
    "phase_ci_deg",
    "snr",
    "pe",
    "lind",
)
#: the UTide options a reconstruction reads (the rest of ``coef.aux.opt`` is the fit's business)
_RECONSTRUCT_OPT = ("twodim", "nodiagn", "nodsatlint", "nodsatnone", "gwchlint", "gwchnone")
#: M2 and S2 beat period [h] (a record shorter than this cannot separate them)
_MS_BEAT_H = 1.0 / (1.0 / 12.0 - 1.0 / 12.4206012)


def datenum(times: pd.DatetimeIndex | Sequence[Any]) -> np.ndarray:
    """UTC times as UTide's day numbers (days since 0000-12-31, 1 Jan of year 1 = day 1) [d].

    The same arithmetic as UTide's own conversion of ``datetime64`` (milliseconds, then days).
    """
    idx = pd.DatetimeIndex(times)
    if idx.tz is not None:
        idx = idx.tz_convert("UTC").tz_localize(None)
    ms = idx.as_unit("ms").asi8.astype(float)
    return ms / 86_400_000.0 + 719_163.0


@dataclass
class TideFit:
    """A harmonic analysis: constituents with intervals, and the record they came from.

    Attributes
    ----------
    constituents : one row per constituent (:data:`CONSTITUENT_COLUMNS`): ``amplitude_m``
        [m, or m s-1 for a current], Greenwich phase lag ``phase_deg`` (UTide's ``g``) [deg],
        their 95 % interval half-widths, ``frequency_cph`` [cycles/h], ``snr`` (signal-to-noise
        ratio), ``pe`` (percent of the tidal energy), ``lind`` (UTide's constituent index).
    mean : the record's mean level (UTide's ``mean``, Z0) [m].
    reftime : UTide's reference time (the record's central time) [day number].
    lat : latitude the nodal corrections use [deg N].
    variable : the fitted canonical variable (``water_level`` or ``current_speed``).
    datum : the datum of the levels (stated by the file or the user).
    start, end : the fitted record's first and last valid time (UTC).
    n : valid samples fitted.
    step_h : the record's step [h].
    residual_std : standard deviation of the record minus the prediction [m].
    options : how ``utide.solve`` was called (:data:`UTIDE_OPTIONS` and what the user changed).
    utide_version : the UTide that fitted.
    warnings : what the record cannot resolve (printed by the CLI).
    """

    constituents: pd.DataFrame
    mean: float
    reftime: float
    lat: float
    variable: str = "water_level"
    datum: str = "not stated"
    start: pd.Timestamp | None = None
    end: pd.Timestamp | None = None
    n: int = 0
    step_h: float = float("nan")
    residual_std: float = float("nan")
    options: dict[str, Any] = field(default_factory=dict)
    utide_version: str = ""
    warnings: list[str] = field(default_factory=list)
    site: str = ""
    fit_id: int | None = None

    @property
    def span_days(self) -> float:
        """Length of the fitted record [d]."""
        if self.start is None or self.end is None:
            return float("nan")
        return (self.end - self.start) / pd.Timedelta(days=1)

    def used(self, min_snr: float = MIN_SNR) -> pd.DataFrame:
        """The constituents a prediction sums: ``snr >= min_snr`` (UTide's reconstruct rule)."""
        c = self.constituents
        return c[c["snr"].to_numpy() >= min_snr] if min_snr > 0 else c

    def coef(self) -> Any:
        """UTide's coefficient structure (a ``utide.utilities.Bunch``) for ``utide.reconstruct``."""
        from utide.utilities import Bunch

        c = self.constituents
        opt = {k: False for k in _RECONSTRUCT_OPT}
        opt.update(notrend=True, prefilt=[])
        return Bunch(
            name=np.asarray(c["name"].to_numpy(), dtype=object),
            A=c["amplitude_m"].to_numpy(dtype=float),
            g=c["phase_deg"].to_numpy(dtype=float),
            A_ci=c["amplitude_ci_m"].to_numpy(dtype=float),
            g_ci=c["phase_ci_deg"].to_numpy(dtype=float),
            mean=float(self.mean),
            slope=0.0,
            aux=Bunch(
                frq=c["frequency_cph"].to_numpy(dtype=float),
                lind=c["lind"].to_numpy(dtype=int),
                reftime=float(self.reftime),
                lat=float(self.lat),
                opt=Bunch(opt),
            ),
        )

    def record(self) -> dict[str, Any]:
        """The fitting record as plain values (for JSON): span, n, datum, latitude, options."""

        def iso(t: pd.Timestamp | None) -> str | None:
            return None if t is None else t.strftime("%Y-%m-%dT%H:%M:%SZ")

        return {
            "site": self.site,
            "fit_id": self.fit_id,
            "variable": self.variable,
            "datum": self.datum,
            "latitude": self.lat,
            "start": iso(self.start),
            "end": iso(self.end),
            "span_days": round(self.span_days, 4),
            "n": self.n,
            "step_h": self.step_h,
            "mean_m": self.mean,
            "residual_std_m": self.residual_std,
            "rayleigh_min": self.options.get("Rayleigh_min", RAYLEIGH_MIN),
            "utide": self.utide_version,
            "options": self.options,
        }


def fit_tide(
    series: pd.Series,
    *,
    lat: float,
    variable: str = "water_level",
    datum: str = "not stated",
    constit: str | Sequence[str] = "auto",
    infer: dict[str, Any] | None = None,
    site: str = "",
) -> TideFit:
    """Fit tidal constituents to a level (or speed) record with ``utide.solve``.

    Parameters
    ----------
    series : values [m] on a UTC DatetimeIndex; NaN steps are left out of the fit.
    lat : latitude of the gauge [deg N] (nodal corrections).
    variable, datum : what the values are and above which datum (recorded).
    constit : ``"auto"`` (UTide's Rayleigh selection, :data:`RAYLEIGH_MIN`) or constituent names.
    infer : UTide's inference dict (``infer_names``, ``reference_names``, ``amp_ratios``,
        ``phase_offsets``), only when the user states the relations.
    site : the site's name (recorded).

    Returns
    -------
    :class:`TideFit`; ``residual_std`` is that of the record minus the prediction of
    :func:`wxops.weather.tide.predict.predict_tide` (the constituents with ``snr >= 2``).
    """
    import utide

    if not (np.isfinite(lat) and -90.0 <= lat <= 90.0):
        raise InputError(f"latitude {lat!r} out of range (-90 .. 90): give the gauge's latitude")
    s = pd.Series(series, dtype=float).dropna()
    if len(s) < 3:
        raise DataError(f"{site or 'the record'}: fewer than 3 valid {variable} values to fit")
    idx = pd.DatetimeIndex(s.index)
    span_h = (idx[-1] - idx[0]) / pd.Timedelta(hours=1)
    warnings: list[str] = []
    if span_h < _MS_BEAT_H:
        warnings.append(
            f"the record spans {span_h / 24:.1f} days, less than the {_MS_BEAT_H / 24:.1f} days "
            f"that separate M2 from S2: the spring-neap cycle is not resolved"
        )
    options = dict(UTIDE_OPTIONS, constit=constit if isinstance(constit, str) else list(constit))
    if infer:
        options["infer"] = infer
    t = datenum(idx)
    try:
        coef = utide.solve(
            t, s.to_numpy(dtype=float), lat=float(lat), verbose=False, epoch="python", **options
        )
    except (ValueError, IndexError, np.linalg.LinAlgError) as exc:
        raise DataError(
            f"{site or 'the record'}: the harmonic analysis failed ({type(exc).__name__}): the "
            f"record ({len(s)} values over {span_h / 24:.1f} days) is too short or too gappy"
        ) from None
    names = [str(n) for n in coef["name"]]
    if not names:
        raise DataError(f"{site or 'the record'}: no constituent resolvable from this record")
    A = np.asarray(coef["A"], dtype=float)
    A_ci = np.asarray(coef["A_ci"], dtype=float)
    frq = np.asarray(coef["aux"]["frq"], dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        snr = A**2 / (A_ci / 1.96) ** 2
    table = pd.DataFrame(
        {
            "name": names,
            "frequency_cph": frq,
            "period_h": np.where(frq > 0, 1.0 / np.where(frq > 0, frq, 1.0), np.inf),
            "amplitude_m": A,
            "amplitude_ci_m": A_ci,
            "phase_deg": np.asarray(coef["g"], dtype=float),
            "phase_ci_deg": np.asarray(coef["g_ci"], dtype=float),
            "snr": snr,
            "pe": 100.0 * A**2 / np.sum(A**2),
            "lind": np.asarray(coef["aux"]["lind"], dtype=int),
        },
        columns=list(CONSTITUENT_COLUMNS),
    )
    steps = np.diff(idx.as_unit("ns").asi8)
    step_h = float(np.median(steps)) / 3.6e12 if len(steps) else float("nan")
    fit = TideFit(
        constituents=table,
        mean=float(coef["mean"]),
        reftime=float(coef["aux"]["reftime"]),
        lat=float(lat),
        variable=variable,
        datum=datum,
        start=idx[0].tz_convert("UTC") if idx.tz is not None else idx[0].tz_localize("UTC"),
        end=idx[-1].tz_convert("UTC") if idx.tz is not None else idx[-1].tz_localize("UTC"),
        n=len(s),
        step_h=step_h,
        options=options,
        utide_version=str(getattr(utide, "__version__", "")),
        warnings=warnings,
        site=site,
    )
    from wxops.weather.tide.predict import predict_tide

    fit.residual_std = float(np.std(s.to_numpy() - predict_tide(fit, idx)))
    return fit
