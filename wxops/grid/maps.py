"""Maps of grid results: open a result, pick a 2-D field, save the report's map figure as PNG.

The figure itself is :func:`wxops.reports.plots.regional.map_figure` (one
drawing for the command and the report's Regional section): coastlines from
cartopy when its Natural Earth files are on disk, else plain lat/lon axes with
the points without data shaded.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from wxops.weather.errors import InputError

__all__ = ["open_result", "plot_map", "select_field"]


def open_result(path: Path):
    """A grid result written by ``wxops grid ...`` (NetCDF or Zarr), loaded."""
    import xarray as xr

    try:
        ds = (
            xr.open_zarr(path, consolidated=False)
            if Path(path).suffix == ".zarr"
            else xr.open_dataset(path)
        )
        ds = ds.load()
    except (OSError, ValueError) as exc:
        raise InputError(
            f"{path}: not a readable grid result ({str(exc).splitlines()[0]})"
        ) from None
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
                raise InputError(
                    f"{axis} {text!r} is not in the result; {axis}: {', '.join(map(str, values))}"
                )
            value = hit[0]
        else:
            value = values[0]
        labels[axis] = value.item() if hasattr(value, "item") else value
        da = da.sel({axis: value})
    unknown = sorted(set(chosen) - set(labels))
    if unknown:
        raise InputError(
            f"{var} has no axis {', '.join(unknown)} (its axes: "
            f"{', '.join(d for d in ds[var].dims)})"
        )
    return da, labels


def _same_number(v: Any, text: str) -> bool:
    try:
        return float(v) == float(text)
    except (TypeError, ValueError):
        return False


def plot_map(
    field, labels: dict[str, Any], png: Path, *, title: str = "", coastlines: bool = True, land=None
) -> str:
    """Draw ``field`` (latitude x longitude) to ``png`` with the report's map figure; returns how
    the coast was drawn (:func:`wxops.reports.plots.regional.map_figure`)."""
    from wxops.reports.plots.regional import map_figure

    fig, how = map_figure(field, labels, land=land, title=title, coastlines=coastlines)
    fig.savefig(png)
    return how
