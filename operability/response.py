"""Limiting-Hs tables from a linear response, RP-H103 8.2.2 guidance (docs/methods.md 5).

With the response ``X(Tz)`` for ``Hs = 1 m`` (PM spectrum unless stated,
constant Tz and direction) the response scales with Hs, so
``Hs_max(Tz) = X_max / X(Tz)|Hs=1``.

Response statistics ``X`` (``statistic``)
    ``"significant"``: significant single amplitude ``2 sqrt(m0)`` [unit of X];
    ``"mpm"``: most probable maximum over ``duration_h``,
    ``sqrt(2 m0 ln N)`` with ``N = duration / Tz_response`` maxima and
    ``Tz_response = 2 pi sqrt(m0/m2)`` of the response spectrum (narrow band,
    Rayleigh amplitudes; 2.2.8.1 applied to the response);
    ``"std"``: standard deviation ``sqrt(m0)``.
    ``m0_response = integral |H(w)|^2 S(w) dw`` for an RAO ``H`` [unit/m].

RAO file (CSV)
    A frequency column: ``omega``/``omega_rad_s``/``w`` [rad/s], or
    ``f_hz``/``freq_hz``/``frequency_hz`` [Hz], or ``period_s``/``t_s`` [s];
    then either ``rao`` (amplitude per unit wave amplitude) with an optional
    ``heading_deg`` column (long form), or one column per heading named by its
    number (wide form). Headings (``convention="wxops"``, default) follow
    :mod:`wxops.operability.limits`: the direction the waves come FROM relative to
    the bow, clockwise (towards starboard), 0 = head seas, 90 = starboard beam.
    ``convention="wamit"``: the propagation direction anticlockwise from the
    bow (x forward, y to port), 180 = head seas, 90 = waves travelling to port
    (coming from starboard), as panel codes such as WAMIT write it; converted
    with ``rel = (180 - beta) mod 360``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.operability import spectra
from wxops.operability.limits import LimitTable
from wxops.weather.choices import (
    RAO_CONVENTIONS,
    RESPONSE_CONVERSIONS,
    RESPONSE_STATISTICS,
    check_choice,
)
from wxops.weather.errors import ConfigError, InputError, WxopsWarning, header_summary, size_of

__all__ = [
    "Rao",
    "read_rao",
    "RaoCoverageWarning",
    "response_per_unit_hs",
    "hs_max_from_rao",
    "hs_max_from_response",
    "read_response_table",
    "mpm_factor",
]

_OMEGA = {"omega": 1.0, "omega_rad_s": 1.0, "w": 1.0, "w_rad_s": 1.0}
_HZ = ("f_hz", "freq_hz", "frequency_hz", "f", "freq", "frequency")
_PERIOD = ("period_s", "t_s", "period")
_HEADING = ("heading_deg", "heading", "direction_deg", "beta", "beta_deg")
_AMP = ("rao", "amplitude", "rao_amp", "amp")


class RaoCoverageWarning(WxopsWarning):
    """The RAO's frequency range misses a noticeable part of the wave spectrum's energy."""


@dataclass(frozen=True, eq=False)
class Rao:
    """A response amplitude operator ``|H(w)|`` [response unit per m of wave amplitude].

    ``omega_rad_s`` ascending [rad/s]; ``amplitude`` shape ``(n_headings, n_omega)``;
    ``headings_deg`` relative wave directions (0 = head seas) or None.
    """

    omega_rad_s: np.ndarray
    amplitude: np.ndarray
    headings_deg: np.ndarray | None = None
    source: str = "RAO"


def read_rao(path: str | Path, *, convention: str = "wxops") -> Rao:
    """Read an RAO CSV (module docstring); ConfigError naming the file and line on bad input."""
    path = Path(path)
    check_choice("RAO heading convention", convention, RAO_CONVENTIONS)
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise ConfigError(
            f"{path}: empty RAO file (expected a header and rows of period/frequency, "
            "heading and amplitude)"
        ) from None
    except OSError as exc:
        raise ConfigError(
            f"{path}: cannot read RAO file: {exc.strerror or type(exc).__name__}"
        ) from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        # the parser's message may quote a line of the file: name the file and the kind of problem only
        raise ConfigError(
            f"{path}: cannot read RAO file ({type(exc).__name__}): not a CSV table "
            "of period/frequency, heading and amplitude in UTF-8"
        ) from None
    df.columns = [str(c).strip().lower() for c in df.columns]
    cols = list(df.columns)
    fcol = next((c for c in cols if c in _OMEGA or c in _HZ or c in _PERIOD), None)
    if fcol is None:
        raise ConfigError(
            f"{path}: no frequency column: need one of omega [rad/s], f_hz [Hz] or "
            f"period_s [s] ({header_summary(cols)})"
        )
    problems: list[str] = []
    f = pd.to_numeric(df[fcol], errors="coerce").to_numpy(dtype=float)
    for k in np.nonzero(~np.isfinite(f) | (f <= 0))[0]:
        problems.append(
            f"line {k + 2}: {fcol}: not a positive number ({size_of(df[fcol].iloc[k])})"
        )
    omega = (
        f
        if fcol in _OMEGA
        else (2 * np.pi * f if fcol in _HZ else 2 * np.pi / np.where(f > 0, f, np.nan))
    )
    hcol = next((c for c in cols if c in _HEADING), None)
    acol = next((c for c in cols if c in _AMP), None)
    wide = [c for c in cols if c != fcol and _is_number(c)]
    if acol is None and not wide:
        raise ConfigError(
            f"{path}: no amplitude column ('rao', or one column per heading in deg; "
            f"{header_summary(cols)})"
        )
    groups: dict[float | None, tuple[np.ndarray, np.ndarray]] = {}
    if acol is not None:
        a = pd.to_numeric(df[acol], errors="coerce").to_numpy(dtype=float)
        _check_amp(a, acol, problems)
        if hcol is None:
            groups[None] = (omega, a)
        else:
            hd = pd.to_numeric(df[hcol], errors="coerce").to_numpy(dtype=float)
            for k in np.nonzero(~np.isfinite(hd))[0]:
                problems.append(f"line {k + 2}: {hcol}: not a number ({size_of(df[hcol].iloc[k])})")
            for key in np.unique(hd[np.isfinite(hd)]):
                sel = hd == key
                groups[float(key)] = (omega[sel], a[sel])
    else:
        for c in wide:
            a = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
            _check_amp(a, c, problems)
            groups[float(c)] = (omega, a)
    if problems:
        raise ConfigError(f"{path}: invalid RAO: " + "; ".join(problems[:20]))
    ref, amps = _common_frequencies(path, groups)
    heads = None
    if any(k is not None for k in groups):
        heads = np.array(list(groups), dtype=float) % 360.0
        if convention == "wamit":
            heads = (180.0 - heads) % 360.0
        order = np.argsort(heads)
        heads, amps = heads[order], [amps[i] for i in order]
    return Rao(omega_rad_s=ref, amplitude=np.array(amps), headings_deg=heads, source=str(path))


def _common_frequencies(
    path: Path, groups: dict[float | None, tuple[np.ndarray, np.ndarray]]
) -> tuple[np.ndarray, list[np.ndarray]]:
    """The frequencies every heading shares (ascending) [rad/s], and each heading's amplitudes.

    ConfigError for a repeated frequency, headings on different frequencies, or no data rows.
    """
    ref = None
    amps = []
    for key, (w, a) in groups.items():
        order = np.argsort(w)
        w, a = w[order], a[order]
        if np.any(np.diff(w) <= 0):
            raise ConfigError(
                f"{path}: repeated frequency in the RAO{'' if key is None else f' (heading {key:g})'}"
            )
        if ref is None:
            ref = w
        elif w.shape != ref.shape or not np.allclose(w, ref):
            raise ConfigError(f"{path}: every heading needs the same frequencies")
        amps.append(a)
    if ref is None or ref.size == 0:  # a header without rows: no heading, or empty arrays
        raise ConfigError(
            f"{path}: no data rows (expected rows of period/frequency, heading and amplitude "
            "under the header)"
        )
    return ref, amps


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def _check_amp(a: np.ndarray, col: str, problems: list[str]) -> None:
    for k in np.nonzero(~np.isfinite(a) | (a < 0))[0]:
        problems.append(f"line {k + 2}: {col} is missing, negative or not a number")


def mpm_factor(n: float | np.ndarray) -> float | np.ndarray:
    """Most probable maximum / significant single amplitude = ``sqrt(ln(N)/2)`` [-]."""
    return np.sqrt(np.log(n) / 2.0)


def _statistic(
    m0: np.ndarray, m2: np.ndarray, statistic: str, duration_h: float | None
) -> np.ndarray:
    if statistic == "significant":
        return 2.0 * np.sqrt(m0)
    if statistic == "std":
        return np.sqrt(m0)
    if statistic == "mpm":
        if not duration_h or duration_h <= 0:
            raise InputError("the most probable maximum needs a duration > 0 h")
        tz_r = 2.0 * np.pi * np.sqrt(m0 / m2)
        n = duration_h * 3600.0 / tz_r
        return np.sqrt(2.0 * m0 * np.log(np.maximum(n, math.e)))
    check_choice("statistic", statistic, RESPONSE_STATISTICS)
    raise AssertionError(f"statistic {statistic!r} has no branch")  # a new choice without code


def response_per_unit_hs(
    rao: Rao,
    tz_s: np.ndarray,
    *,
    gamma: float | None = None,
    statistic: str = "significant",
    duration_h: float | None = None,
    n_omega: int = 4000,
) -> pd.DataFrame:
    """Response ``X(Tz)`` for ``Hs = 1 m`` per heading, with spectral moments and coverage.

    The spectrum (PM, or JONSWAP ``gamma`` with ``Tp`` from RP-H103 2.2.6.8)
    is evaluated on ``n_omega`` points over the RAO's frequency range, where
    ``|H|`` is linearly interpolated. ``coverage`` = fraction of the wave
    spectrum's ``m0`` inside that range; below 0.99 a
    :class:`RaoCoverageWarning` is issued.
    """
    tz = np.atleast_1d(np.asarray(tz_s, dtype=float))
    w = np.linspace(rao.omega_rad_s[0], rao.omega_rad_s[-1], n_omega)
    heads = rao.headings_deg if rao.headings_deg is not None else np.array([np.nan])
    h2 = np.array([np.interp(w, rao.omega_rad_s, a) ** 2 for a in rao.amplitude])
    rows = []
    low_cov = []
    for t in tz:  # a handful of periods, not time steps
        tp = float(spectra.tp_from_tz(t, gamma))
        s = spectra.spectrum(w, 1.0, tp, gamma)
        wide = spectra.default_omega(tp)
        cov = np.trapezoid(s, w) / spectra.spectral_moment(
            wide, spectra.spectrum(wide, 1.0, tp, gamma), 0
        )
        if cov < 0.99:
            low_cov.append(f"Tz {t:g} s: {cov:.3f}")
        m0 = np.trapezoid(h2 * s, w, axis=1)
        m2 = np.trapezoid(h2 * s * w**2, w, axis=1)
        x = _statistic(m0, m2, statistic, duration_h)
        for hd, a0, a2, xv in zip(heads, m0, m2, x):
            rows.append(
                {
                    "tz": t,
                    "heading_deg": hd,
                    "m0": a0,
                    "m2": a2,
                    "tz_response": 2 * np.pi * np.sqrt(a0 / a2) if a2 > 0 else np.nan,
                    "x_per_hs": xv,
                    "coverage": cov,
                }
            )
    if low_cov:
        warnings.warn(
            f"{rao.source}: the RAO's frequency range covers less than 99 % of the wave "
            f"spectrum's energy ({', '.join(low_cov)}); the response is underestimated",
            RaoCoverageWarning,
            stacklevel=2,
        )
    return pd.DataFrame(rows)


def hs_max_from_rao(
    rao: Rao,
    x_max: float,
    *,
    tz_s: np.ndarray | None = None,
    gamma: float | None = None,
    statistic: str = "significant",
    duration_h: float | None = None,
    name: str | None = None,
) -> LimitTable:
    """Limiting-Hs table ``Hs_max(Tz) = X_max / X(Tz)|Hs=1``, per heading (RP-H103 8.2.2).

    ``tz_s`` default: 3 to 15 s in 0.5 s steps. ``gamma`` None = the PM
    spectrum of docs/methods.md 5, else JONSWAP with that gamma (``Tp`` from ``Tz``
    by the 2.2.6.8 relation). The default name states the statistic and the
    spectrum. Zero response gives no limit from this response: ``Hs_max`` is
    capped at 99 m.
    """
    if x_max <= 0:
        raise InputError(f"the response limit must be > 0, got {x_max:g}")
    tz = np.arange(3.0, 15.01, 0.5) if tz_s is None else np.asarray(tz_s, dtype=float)
    df = response_per_unit_hs(rao, tz, gamma=gamma, statistic=statistic, duration_h=duration_h)
    x = df["x_per_hs"].to_numpy().reshape(tz.size, -1).T
    with np.errstate(divide="ignore"):
        hs = np.minimum(np.where(x > 0, x_max / x, np.inf), 99.0)
    spec = "PM" if gamma is None or gamma == 1 else f"JONSWAP gamma {float(gamma):g}"
    stat = f"mpm {duration_h:g} h" if statistic == "mpm" and duration_h else statistic
    label = name or f"{Path(rao.source).stem} {stat} <= {x_max:g} ({spec})"
    return LimitTable(
        name=label,
        period_variable="tz",
        periods_s=tz,
        hs_max_m=hs if rao.headings_deg is not None else hs[0],
        directions_deg=rao.headings_deg,
    )


def read_response_table(path: str | Path) -> LimitTable:
    """A response-per-unit-Hs table (CSV like a limit table with a value column ``x_per_hs``).

    Returned as a :class:`LimitTable` whose ``hs_max_m`` holds ``X`` per m of Hs.
    """
    from wxops.operability.limits_io import read_csv_table

    return read_csv_table(path, value_columns=("x_per_hs", "x", "response_per_hs", "response"))


def hs_max_from_response(
    response: LimitTable | str | Path,
    x_max: float,
    *,
    convert: str | None = None,
    duration_h: float | None = None,
    name: str | None = None,
) -> LimitTable:
    """``Hs_max = X_max / X|Hs=1`` from a response-per-unit-Hs table (RP-H103 8.2.2).

    ``convert="significant-to-mpm"`` turns a table of significant amplitudes
    into most probable maxima over ``duration_h`` with ``sqrt(ln(N)/2)``,
    ``N = duration / Tz`` (the sea state's Tz stands in for the response's:
    an approximation, stated). ``None`` uses the table as given.
    """
    table = read_response_table(response) if not isinstance(response, LimitTable) else response
    if x_max <= 0:
        raise InputError(f"the response limit must be > 0, got {x_max:g}")
    if convert is not None:
        check_choice("convert", convert, RESPONSE_CONVERSIONS)
    x = table.hs_max_2d.copy()
    if convert == "significant-to-mpm":
        if table.period_variable != "tz":
            raise InputError("significant-to-mpm needs a table in Tz")
        if not duration_h or duration_h <= 0:
            raise InputError("significant-to-mpm needs a duration > 0 h")
        x = x * np.asarray(mpm_factor(duration_h * 3600.0 / table.periods_s))[None, :]
    with np.errstate(divide="ignore"):
        hs = np.minimum(np.where(x > 0, x_max / x, np.inf), 99.0)
    return LimitTable(
        name=name or f"{table.name} <= {x_max:g}",
        period_variable=table.period_variable,
        periods_s=table.periods_s,
        hs_max_m=hs if table.directional else hs[0],
        directions_deg=table.directions_deg,
        extrapolate=table.extrapolate,
        direction_method=table.direction_method,
        symmetric=table.symmetric,
    )
