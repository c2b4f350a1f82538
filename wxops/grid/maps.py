"""Maps of grid results (matplotlib; coastlines from cartopy when its data are available offline).

Without cartopy's Natural Earth files (no network here), the map uses plain
latitude/longitude axes and shades the points without data (land, for a
wave model) in grey with their outline drawn: the grid's own coastline.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wxops.weather.errors import InputError

__all__ = ["open_result", "select_field", "plot_map"]


def open_result(path: Path):
    """A grid result written by ``wxops grid ...`` (NetCDF or Zarr), loaded."""
    import xarray as xr

    try:
        ds = xr.open_zarr(path) if Path(path).suffix == ".zarr" else xr.open_dataset(path)
        ds = ds.load()
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a readable grid result ({str(exc).splitlines()[0]})") from None
    if "latitude" not in ds.dims or "longitude" not in ds.dims:
        raise InputError(f"{path}: not a grid result (no latitude/longitude dimensions)")
    return ds


def select_field(ds, var: str, chosen: dict[str, str]):
    """The 2-D field of ``var`` at the labels ``chosen`` (first label of any axis not given)."""
    if var not in ds.data_vars:
        maps = [v for v in ds.data_vars if {"latitude", "longitude"} <= set(ds[v].dims)]
        raise InputError(f"no variable {var!r} in the result; variables: {', '.join(maps)}")
    da = ds[var]
    labels: dict[str, Any] = {}
    for axis in [d for d in da.dims if d not in ("latitude", "longitude")]:
        values = ds[axis].values
        if axis in chosen:
            text = chosen[axis]
            hit = [v for v in values if str(v) == text or _same_number(v, text)]
            if not hit:
                raise InputError(f"{axis} {text!r} is not in the result; {axis}: "
                                 f"{', '.join(map(str, values))}")
            value = hit[0]
        else:
            value = values[0]
        labels[axis] = value.item() if hasattr(value, "item") else value
        da = da.sel({axis: value})
    unknown = sorted(set(chosen) - set(labels))
    if unknown:
        raise InputError(f"{var} has no axis {', '.join(unknown)} (its axes: "
                         f"{', '.join(d for d in ds[var].dims)})")
    return da, labels


def _same_number(v: Any, text: str) -> bool:
    try:
        return float(v) == float(text)
    except (TypeError, ValueError):
        return False


def _coastline_file() -> Path | None:
    """Cartopy's 1:50m Natural Earth coastline if it is already on disk (never downloaded here)."""
    try:
        from cartopy import config
    except ImportError:
        return None
    rel = Path("shapefiles") / "natural_earth" / "physical" / "ne_50m_coastline.shp"
    for base in (config.get("pre_existing_data_dir"), config.get("data_dir")):
        if base and (Path(base) / rel).is_file():
            return Path(base) / rel
    return None


def plot_map(field, labels: dict[str, Any], png: Path, *, title: str = "", coastlines: bool = True,
             land=None) -> str:
    """Draw ``field`` (latitude x longitude) to ``png``; returns how the coast was drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lat = field["latitude"].values
    lon = field["longitude"].values
    z = np.ma.masked_invalid(field.values)
    how = "plain lat/lon axes, points without data shaded"
    fig = plt.figure(figsize=(8.0, 6.5), dpi=110)
    ax = None
    if coastlines and _coastline_file() is not None:
        try:
            import cartopy.crs as ccrs
            import cartopy.feature as cfeature

            ax = fig.add_subplot(1, 1, 1, projection=ccrs.PlateCarree())
            feat = cfeature.NaturalEarthFeature("physical", "coastline", "50m")
            ax.add_feature(feat, edgecolor="k", facecolor="none", linewidth=0.6)
            how = "cartopy coastlines"
        except Exception:  # noqa: BLE001 - any failure to get coastlines means plain axes
            fig.clf()
            ax = None
    if ax is None:
        ax = fig.add_subplot(1, 1, 1)
        ax.set_xlabel("longitude [deg E]")
        ax.set_ylabel("latitude [deg N]")
        ax.set_aspect(1.0 / max(np.cos(np.radians(np.nanmean(lat))), 0.2))
    nodata = ~np.isfinite(field.values)
    ax.pcolormesh(lon, lat, np.ma.masked_where(~nodata, np.ones_like(field.values)), cmap="Greys",
                  vmin=0, vmax=3, shading="nearest")
    mesh = ax.pcolormesh(lon, lat, z, shading="nearest", cmap="viridis")
    if nodata.any() and not nodata.all():
        ax.contour(lon, lat, nodata.astype(float), levels=[0.5], colors="k", linewidths=0.5)
    units = field.attrs.get("units", "")
    fig.colorbar(mesh, ax=ax, shrink=0.8, label=f"{field.name} [{units}]" if units else str(field.name))
    ax.set_title((title + "\n" if title else "") + ", ".join(f"{k} = {v}" for k, v in labels.items()),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return how
