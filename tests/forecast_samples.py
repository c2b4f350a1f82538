"""Forecast test files written from REAL series (labelled as such in every file written).

- :func:`write_grib`: GRIB2 messages written with ecCodes (regular lat/lon, reduced
  Gaussian N32 or Lambert conformal grid), several issues x lead times x ensemble members, whose values at
  the sea point nearest the site are a real series; "land" (missing) covers the grid
  points nearest the site so the reader must find the nearest *sea* point.
- :func:`ar1_archive`: a forecast archive built from a real series with a documented,
  seeded error model: ``forecast = truth + e``, with ``e`` AR(1) across lead time
  (``e_k = phi e_(k-1) + sigma * eps_k``, ``e_(-1) = 0``, ``eps`` iid N(0, 1)), so
  ``var(e_k) = sigma^2 (1 - phi^(2(k+1))) / (1 - phi^2)`` grows with lead time; each
  member and issue draws its own errors (statsmodels ``ArmaProcess`` simulates them).
- :func:`write_netcdf_archive`: such an archive as a NetCDF forecast archive with
  dimensions ``forecast_reference_time`` x ``step`` (x ``number``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

LABEL = "TEST FILE written by tests/forecast_samples.py from a REAL series: {what}"

#: ECMWF WAM GRIB parameter ids (centre 98) of the variables written
PARAM_IDS = {"hs": 140229, "tp": 140231, "wave_dir": 140230}


def central_angle(lat: float, lon: float, lats: np.ndarray, lons: np.ndarray) -> np.ndarray:
    """Great-circle angle [rad] by the spherical law of cosines (an independent formula from the reader's)."""
    p1, p2 = np.radians(lat), np.radians(lats)
    c = np.sin(p1) * np.sin(p2) + np.cos(p1) * np.cos(p2) * np.cos(np.radians(lons - lon))
    return np.arccos(np.clip(c, -1, 1))


def _land_around(
    lats: np.ndarray, lons: np.ndarray, lat: float, lon: float, n_land: int
) -> np.ndarray:
    d = (lats - lat) ** 2 + ((lons - lon + 180) % 360 - 180) ** 2 * np.cos(np.radians(lat)) ** 2
    land = np.zeros(lats.size, bool)
    land[np.argsort(d, kind="stable")[:n_land]] = True
    return land


def write_grib(
    path: Path,
    values: np.ndarray,
    *,
    issues: pd.DatetimeIndex,
    leads_h: np.ndarray,
    site: tuple[float, float],
    grid: str = "regular",
    variable: str = "hs",
    members: int | None = None,
    n_land: int = 2,
    what: str = "",
) -> dict:
    """Write GRIB2 messages; ``values`` has shape (issues, members or 1, leads) [canonical units].

    Returns the point the reader must find: ``{"lat", "lon"}`` of the nearest sea point
    (every sea point carries the series; ``n_land`` points nearest the site are missing).
    """
    import eccodes

    sample = {
        "regular": "regular_ll_sfc_grib2",
        "reduced": "reduced_gg_pl_32_grib2",
        "lambert": "GRIB2",
    }[grid]
    out: dict = {}
    with open(path, "wb") as f:
        for i, t in enumerate(issues):
            for k in range(values.shape[1]):
                for j, lead in enumerate(leads_h):
                    h = eccodes.codes_grib_new_from_samples(sample)
                    if grid == "regular":
                        lat0, lon0 = round(site[0]) + 2.0, round(site[1]) - 2.0
                        for key, v in (
                            ("Ni", 9),
                            ("Nj", 9),
                            ("latitudeOfFirstGridPointInDegrees", lat0),
                            ("longitudeOfFirstGridPointInDegrees", lon0 % 360),
                            ("latitudeOfLastGridPointInDegrees", lat0 - 4.0),
                            ("longitudeOfLastGridPointInDegrees", (lon0 + 4.0) % 360),
                            ("iDirectionIncrementInDegrees", 0.5),
                            ("jDirectionIncrementInDegrees", 0.5),
                        ):
                            eccodes.codes_set(h, key, v)
                        eccodes.codes_set_values(
                            h, np.zeros(81)
                        )  # numberOfDataPoints follows the values
                    elif (
                        grid == "lambert"
                    ):  # Lambert conformal, 20 x 20 points of 20 km south-west of the site
                        eccodes.codes_set(h, "gridDefinitionTemplateNumber", 30)
                        for key, v in (
                            ("Nx", 20),
                            ("Ny", 20),
                            ("latitudeOfFirstGridPointInDegrees", site[0] - 1.5),
                            ("longitudeOfFirstGridPointInDegrees", (site[1] - 2.0) % 360),
                            ("LaDInDegrees", round(site[0])),
                            ("LoVInDegrees", round(site[1]) % 360),
                            ("Latin1InDegrees", round(site[0])),
                            ("Latin2InDegrees", round(site[0])),
                            ("DxInMetres", 20000),
                            ("DyInMetres", 20000),
                        ):
                            eccodes.codes_set(h, key, v)
                        eccodes.codes_set_values(h, np.zeros(400))
                    eccodes.codes_set(h, "centre", 98)
                    eccodes.codes_set(h, "dataDate", int(t.strftime("%Y%m%d")))
                    eccodes.codes_set(h, "dataTime", int(t.strftime("%H%M")))
                    if members is not None:
                        eccodes.codes_set(h, "productDefinitionTemplateNumber", 1)
                        eccodes.codes_set(h, "typeOfEnsembleForecast", 3)
                        eccodes.codes_set(h, "perturbationNumber", k)
                        eccodes.codes_set(h, "numberOfForecastsInEnsemble", members)
                    eccodes.codes_set(h, "paramId", PARAM_IDS[variable])
                    eccodes.codes_set(h, "stepUnits", 1)
                    eccodes.codes_set(h, "forecastTime", int(lead))
                    lats = eccodes.codes_get_array(h, "latitudes")
                    lons = eccodes.codes_get_array(h, "longitudes")
                    land = _land_around(lats, lons, site[0], site[1], n_land)
                    field = np.full(lats.size, float(values[i, k, j]))
                    field[land | ~np.isfinite(field)] = 9999.0  # land, and gaps of the real series
                    eccodes.codes_set(h, "bitmapPresent", 1)
                    eccodes.codes_set(h, "missingValue", 9999.0)
                    eccodes.codes_set_values(h, field)
                    eccodes.codes_write(h, f)
                    eccodes.codes_release(h)
                    if not out:
                        d = (lats - site[0]) ** 2 + (
                            (lons - site[1] + 180) % 360 - 180
                        ) ** 2 * np.cos(np.radians(site[0])) ** 2
                        sea = np.flatnonzero(~land)
                        km = central_angle(site[0], site[1], lats[sea], lons[sea])
                        b = sea[int(np.argmin(km))]
                        out = {
                            "lat": float(lats[b]),
                            "lon": float((lons[b] + 180) % 360 - 180),
                            "land_nearest": bool(land[int(np.argmin(d))]),
                        }
    return out


def ar1_errors(
    n_issues: int, n_members: int, n_leads: int, *, phi: float, sigma: float, seed: int
) -> np.ndarray:
    """AR(1) errors across lead time, shape (issues, members, leads), from zero at lead -1 (module doc)."""
    from statsmodels.tsa.arima_process import ArmaProcess

    rng = np.random.default_rng(seed)
    proc = ArmaProcess(ar=[1.0, -phi], ma=[1.0])
    e = proc.generate_sample(
        nsample=(n_issues * n_members, n_leads),
        scale=sigma,
        axis=1,
        burnin=0,
        distrvs=rng.standard_normal,
    )
    return e.reshape(n_issues, n_members, n_leads)


def ar1_variance(k: np.ndarray, phi: float, sigma: float) -> np.ndarray:
    """Closed-form ``var(e_k)`` of :func:`ar1_errors` (lead index k = 0, 1, ...)."""
    k = np.asarray(k, float)
    return sigma**2 * (1 - phi ** (2 * (k + 1))) / (1 - phi**2)


def ar1_archive(
    truth: pd.Series,
    issues: pd.DatetimeIndex,
    *,
    horizon_h: int,
    step_h: int = 1,
    n_members: int = 1,
    phi: float = 0.9,
    sigma: float = 0.1,
    seed: int = 1,
    bias_m: float = 0.0,
) -> np.ndarray:
    """Forecast values (issues, members, leads) = truth at valid time + AR(1) error (+ bias), >= 0.

    ``truth`` must be defined at every valid time (a regular series without gaps there).
    """
    leads = np.arange(0, horizon_h + 1, step_h)
    valid = (
        issues.tz_convert(None).to_numpy()[:, None]
        + (leads * 3600 * 10**9).astype("timedelta64[ns]")[None, :]
    )
    x = (
        truth.reindex(pd.DatetimeIndex(valid.ravel(), tz="UTC"))
        .to_numpy(float)
        .reshape(valid.shape)
    )
    e = ar1_errors(len(issues), n_members, leads.size, phi=phi, sigma=sigma, seed=seed)
    return np.maximum(x[:, None, :] + e + bias_m, 0.0)


def write_netcdf_archive(
    path: Path,
    values: np.ndarray,
    *,
    issues: pd.DatetimeIndex,
    leads_h: np.ndarray,
    ensemble: bool,
    what: str,
    variable: str = "swh",
) -> None:
    """A NetCDF forecast archive: ``swh(forecast_reference_time[, number], step)`` with step in hours."""
    import xarray as xr

    dims = (
        ("forecast_reference_time", "number", "step")
        if ensemble
        else ("forecast_reference_time", "step")
    )
    data = values if ensemble else values[:, 0, :]
    coords = {
        "forecast_reference_time": issues.tz_localize(None),
        "step": ("step", np.asarray(leads_h, float), {"units": "hours", "long_name": "lead time"}),
    }
    if ensemble:
        coords["number"] = np.arange(values.shape[1])
    ds = xr.Dataset(
        {variable: (dims, data, {"units": "m"})},
        coords=coords,
        attrs={"title": LABEL.format(what=what), "latitude": 43.525, "longitude": -70.141},
    )
    ds.to_netcdf(path)
