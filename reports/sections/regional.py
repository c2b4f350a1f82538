"""Regional section: a grid result (``wxops grid ...``) as maps and tables (docs/methods.md 12).

Config (REPORT.toml)::

    [regional]
    result = "erai_windows.nc"          # written by wxops grid windows|persistence|operability|simulate
    variables = ["wait_mean_h"]          # default: the analysis' main variable
    periods = ["Jun", "Sep"]             # default: every period of the result, at most 4
    best = 10                            # rows of the best-points table

Per variable and period: a map (the first label of the other axes: duration,
criterion, limit, unless ``select`` names one, e.g. ``select = ["duration_h=24"]``),
a table of the spread across sea points (P10/P50/P90, mean), and the best
points (lowest value for waits and durations, highest for probabilities and
operability): "which part of the zone has the shortest January waits".
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
from pydantic import Field

from wxops.reports.cells import count_text
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.regional import map_figure
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.errors import ConfigError, InputError
from wxops.weather.validation import ConfigPath, PositiveFloat, Schema

__all__ = ["SPEC", "build", "MAIN"]

#: the variable shown by default per analysis
MAIN = {
    "windows": "wait_mean_h",
    "persistence": "tau_c_h",
    "operability": "operability",
    "simulate": "p50_h",
}
_HIGHER_IS_BETTER = ("p_", "operability", "tau_c", "Nc", "n_windows")


class RegionalOptions(Schema):
    """``[regional]`` of REPORT.toml (docs/reports.md)."""

    result: ConfigPath = Field(
        description="name a grid result file (wxops grid windows ... --out FILE.nc)"
    )
    variables: list[str] | None = None
    periods: list[str] | None = None
    select: list[str] | None = None
    best: PositiveFloat = 10


SPEC = SectionSpec(
    name="regional",
    title="Regional screening",
    order=70,
    options=RegionalOptions,
    min_steps=0,  # reads forecasts / a grid result, not the site series
)


def _open(path):
    import xarray as xr

    try:
        with (
            xr.open_zarr(path, consolidated=False)
            if str(path).endswith(".zarr")
            else xr.open_dataset(path)
        ) as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise InputError(
            f"regional.result: {path}: not a readable grid result ({str(exc).splitlines()[0]})"
        ) from None


def _select(ds, var: str, period: str, chosen: dict[str, str]):
    da = ds[var]
    labels = {}
    for axis in [d for d in da.dims if d not in ("latitude", "longitude")]:
        values = list(ds[axis].values)
        want = period if axis == "period" else chosen.get(axis)
        hit = [v for v in values if want is not None and (str(v) == want or _num_eq(v, want))]
        if want is not None and not hit:
            raise ConfigError(
                f"regional: {axis} {want!r} is not in the result ({', '.join(map(str, values))})"
            )
        value = hit[0] if hit else values[0]
        labels[axis] = value.item() if hasattr(value, "item") else value
        da = da.sel({axis: value})
    return da, labels


def _num_eq(v, text) -> bool:
    try:
        return float(v) == float(text)
    except (TypeError, ValueError):
        return False


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The Regional section from a grid result file (``result`` in the section's config)."""
    from pathlib import Path

    s = Section("regional", "Regional screening")
    raw = cfg.get("result")
    if not raw:
        raise ConfigError("regional.result: give the grid result file (from wxops grid ...)")
    path = Path(raw)
    if not path.is_absolute() and ctx.base_dir is not None:
        path = Path(ctx.base_dir) / path
    ds = _open(path)
    analysis = ds.attrs.get("analysis", "")
    variables = list(cfg.get("variables") or [MAIN.get(analysis, "")])
    unknown = [v for v in variables if v not in ds.data_vars]
    if unknown:
        raise ConfigError(
            f"regional.variables: {', '.join(unknown)} not in {path.name} "
            f"(it has {', '.join(v for v in ds.data_vars if ds[v].ndim > 2)})"
        )
    periods = list(cfg.get("periods") or [str(p) for p in ds["period"].values][:4])
    chosen = dict(x.split("=", 1) for x in (cfg.get("select") or []) if "=" in x)
    best_n = int(cfg.get("best", 10))
    status = ds["point_status"].values
    land = status == 1
    counts = {
        m: int((status == k).sum())
        for k, m in zip(
            ds["point_status"].attrs.get("flag_values", []),
            str(ds["point_status"].attrs.get("flag_meanings", "")).split(),
        )
    }
    params = json.loads(ds.attrs.get("parameters", "{}") or "{}")
    s.text.append(
        f"{ds.attrs.get('title', 'grid result')} on grid '{ds.attrs.get('grid', '?')}', "
        f"{ds.attrs.get('time_coverage_start', '?')} to {ds.attrs.get('time_coverage_end', '?')} "
        f"(step {ds.attrs.get('time_step_hours', '?')} h), {ds.sizes['latitude']} x {ds.sizes['longitude']} "
        f"points: " + ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in counts.items()) + ". "
        "Every point's numbers are the site command's on that point's series (docs/methods.md 12)."
    )
    if params:
        s.text.append(
            "Parameters: "
            + "; ".join(f"{k} = {v}" for k, v in params.items() if v is not None)
            + "."
        )
    if counts.get("short_record"):
        s.warnings.append(
            f"{count_text(counts['short_record'], 'point')} have fewer than 5 years of usable data: "
            "too short for planning statistics (RP-H103 8.3.4, docs/methods.md 3)."
        )
    spread_rows = []
    best_rows = []
    for var in variables:
        for period in periods:
            da, labels = _select(ds, var, period, chosen)
            fig, how = map_figure(
                da, labels, land=land, title=f"{var} ({analysis})", caption=ctx.caption
            )
            tag = "_".join(str(v) for v in labels.values())
            s.figures.append(
                FigureItem(
                    f"map_{var}_{tag}",
                    f"{var}: {', '.join(f'{k} {v}' for k, v in labels.items())}",
                    fig,
                    note=how,
                )
            )
            x = da.values
            ok = np.isfinite(x)
            q = np.percentile(x[ok], [10, 50, 90]) if ok.any() else [np.nan] * 3
            spread_rows.append(
                {
                    "variable": var,
                    **labels,
                    "points": int(ok.sum()),
                    "mean": float(x[ok].mean()) if ok.any() else np.nan,
                    "p10": q[0],
                    "p50": q[1],
                    "p90": q[2],
                }
            )
            higher = var.startswith(_HIGHER_IS_BETTER)
            iy, ix = np.nonzero(ok)
            order = np.argsort(-x[ok] if higher else x[ok], kind="stable")[:best_n]
            for rank, k in enumerate(order, 1):
                best_rows.append(
                    {
                        "variable": var,
                        **labels,
                        "rank": rank,
                        "latitude": float(ds["latitude"][iy[k]]),
                        "longitude": float(ds["longitude"][ix[k]]),
                        "value": float(x[ok][k]),
                    }
                )
    s.tables.append(
        Table(
            "spread",
            "Across sea points: mean and P10/P50/P90",
            pd.DataFrame(spread_rows),
            note="Over the points with a value (land and points without a result left out).",
        )
    )
    s.tables.append(
        Table(
            "best",
            f"Best {count_text(best_n, 'point')} per variable and period",
            pd.DataFrame(best_rows),
            note="Lowest value for waits and durations, highest for probabilities, "
            "operability, calm durations and counts.",
        )
    )
    return s
