"""Plots of the Regional section: a map of one grid-result variable (docs/methods.md 12).

Coastlines come from cartopy only when its Natural Earth files are already on
disk (never downloaded while a report is built); otherwise the map has plain
latitude/longitude axes and the points without data (land, for a wave model)
are shaded grey with their outline drawn: the grid's own coastline.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from wxops.reports.style import add_caption, styled

__all__ = ["coastline_file", "map_figure"]


def coastline_file() -> Path | None:
    """Cartopy's 1:50m Natural Earth coastline if it is already on disk, else None."""
    try:
        from cartopy import config
    except ImportError:
        return None
    rel = Path("shapefiles") / "natural_earth" / "physical" / "ne_50m_coastline.shp"
    for base in (config.get("pre_existing_data_dir"), config.get("data_dir")):
        if base and (Path(base) / rel).is_file():
            return Path(base) / rel
    return None


def map_figure(
    field,
    labels: dict[str, Any],
    *,
    land=None,
    title: str = "",
    caption: str = "",
    coastlines: bool = True,
) -> tuple[Figure, str]:
    """``field`` (an xarray DataArray over latitude x longitude) as a map; (figure, how the coast is drawn).

    ``land``: boolean (latitude x longitude), points without data [default: where ``field`` is NaN];
    sea points without a value for this field stay white.
    """
    lat = field["latitude"].values
    lon = field["longitude"].values
    values = np.asarray(field.values, dtype=float)
    nodata = ~np.isfinite(values) if land is None else np.asarray(land, dtype=bool)
    how = "plain lat/lon axes, points without data shaded"
    with styled():
        fig = Figure(figsize=(8.0, 6.5), dpi=110)
        ax = None
        if coastlines and coastline_file() is not None:
            try:
                import cartopy.crs as ccrs
                import cartopy.feature as cfeature

                ax = fig.add_subplot(1, 1, 1, projection=ccrs.PlateCarree())
                ax.add_feature(
                    cfeature.NaturalEarthFeature("physical", "coastline", "50m"),
                    edgecolor="k",
                    facecolor="none",
                    linewidth=0.6,
                )
                how = "cartopy coastlines"
            except Exception:
                fig.clf()
                ax = None
        if ax is None:
            ax = fig.add_subplot(1, 1, 1)
            ax.set_xlabel("longitude [deg E]")
            ax.set_ylabel("latitude [deg N]")
            ax.set_aspect(1.0 / max(float(np.cos(np.radians(np.nanmean(lat)))), 0.2))
        ax.pcolormesh(
            lon,
            lat,
            np.ma.masked_where(~nodata, np.ones_like(values)),
            cmap="Greys",
            vmin=0,
            vmax=3,
            shading="nearest",
            rasterized=True,
        )
        # rasterized: a bitmap inside the SVG keeps the HTML and PDF small
        mesh = ax.pcolormesh(
            lon,
            lat,
            np.ma.masked_invalid(values),
            shading="nearest",
            cmap="viridis",
            rasterized=True,
        )
        if nodata.any() and not nodata.all():
            ax.contour(lon, lat, nodata.astype(float), levels=[0.5], colors="k", linewidths=0.5)
        units = field.attrs.get("units", "")
        fig.colorbar(
            mesh, ax=ax, shrink=0.8, label=f"{field.name} [{units}]" if units else str(field.name)
        )
        ax.set_title(
            (title + "\n" if title else "")
            + ", ".join(f"{k} = {_label(v)}" for k, v in labels.items()),
            fontsize=10,
        )
        if caption:
            add_caption(fig, caption)
    return fig, how


def _label(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)
