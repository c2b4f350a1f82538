"""Regional screening commands: ``wxops grid add|list|info|windows|persistence|operability|simulate|map``.

Every site statistic over every point of a gridded hindcast (docs/methods.md 12), on
dask.distributed: the same options and the same kernels as the site commands,
results as a CF NetCDF/Zarr Dataset (``--out``) and a long table of the points
(``--points``, or ``--format csv`` on stdout).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.context import AppContext, pass_app
from wxops.output import apply_options, emit, format_option
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas and numpy load inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = ["COMMANDS", "grid"]


@click.group()
def grid() -> None:
    """Regional screening: site statistics at every point of a gridded hindcast (docs/methods.md 12).

    \b
    Examples:
      wxops grid add erai data/era-interim/*.nc
      wxops grid windows erai --hs 2 --durations 24,48 --by month --out erai_windows.nc
      wxops grid map erai_windows.nc --var wait_mean_h --period Jun --duration 24 --out jun.png
    \b
    Runs on a LocalCluster with one worker per core (--workers N), or on an
    existing dask cluster (--scheduler tcp://host:8786). Results are written per
    block: a re-run after an interruption computes only the missing blocks.
    """


# ---------------------------------------------------------------- registration


@grid.command("add")
@click.argument("name")
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "--chunks",
    default=None,
    metavar="LAT,LON",
    help="Points per block, e.g. 10,10 [default: about 64 MB of values per block, "
    "at least 32 blocks].",
)
@click.option(
    "--map",
    "mapping",
    multiple=True,
    metavar="CANONICAL=VARIABLE",
    help="Map a variable to a canonical one, e.g. --map hs=VHM0 (repeatable).",
)
@click.option(
    "--zarr",
    "zarr_path",
    type=click.Path(path_type=Path),
    default=None,
    help="Rechunk once into this Zarr store (whole time axis per chunk) and register it "
    "instead of the files.",
)
@click.option("--replace", is_flag=True, help="Replace a grid registered under NAME.")
@format_option
@pass_app
def add(
    app: AppContext,
    name: str,
    files: tuple[Path, ...],
    chunks: str | None,
    mapping: tuple[str, ...],
    zarr_path: Path | None,
    replace: bool,
    fmt: str,
) -> None:
    """Register a gridded hindcast (NetCDF files split along time, or a Zarr store) under NAME.

    The store keeps its metadata and provenance (files, sizes, sha256,
    variables, dimensions, chunking); the values stay in the files.

    \b
    Examples:
      wxops grid add erai test.nc ecmwf.nc
      wxops grid add nsea era5_*.nc --chunks 8,8 --zarr nsea.zarr
    """
    from wxops.commands.data import parse_mapping
    from wxops.grid.registry import register_grid
    from wxops.grid.source import open_grid, parse_chunks

    ch = parse_chunks(chunks)
    maps = parse_mapping(mapping)
    paths = list(files)
    if zarr_path is not None:
        paths = [
            _rechunk_to_zarr(
                open_grid(paths, name=name, chunks=ch, mapping=maps or None), paths, zarr_path
            )
        ]
    row = register_grid(
        app.store(),
        name,
        paths,
        chunks=ch,
        mapping=maps or None,
        replace=replace,
        sources=list(files),
    )
    emit(_row_summary(row), fmt, title=f"registered grid {name!r} in {app.db_path}")


def _rechunk_to_zarr(src, paths: list[Path], target: Path) -> Path:
    """The source files' mapped variables, rechunked (time whole, space as the grid's), as Zarr."""
    import xarray as xr

    if target.exists():
        raise InputError(f"{target}: exists; remove it or choose another --zarr path")
    ds = xr.open_mfdataset(
        [str(p) for p in paths],
        combine="by_coords",
        chunks={},
        data_vars="minimal",
        coords="minimal",
        compat="override",
        join="outer",
    )
    keep = list(src.raw)
    cy, cx = src.chunks[0][0], src.chunks[1][0]
    out = ds[keep]
    dims = out[keep[0]].dims
    out = out.chunk({dims[0]: -1, dims[1]: cy, dims[2]: cx})
    for v in out.variables:
        out[v].encoding = {}
    tmp = target.with_name(f".{target.name}.{uuid.uuid4().hex}.tmp")
    try:
        out.to_zarr(tmp, mode="w", consolidated=False)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return target


def _row_summary(row: dict[str, Any]) -> list[dict[str, Any]]:
    import pandas as pd

    return [
        {
            "grid": row["name"],
            "format": row["data_format"],
            "points": f"{row['n_latitude']} x {row['n_longitude']}",
            "sea_points": row["n_sea"],
            "start": pd.Timestamp(row["start_time"]).tz_localize("UTC"),
            "end": pd.Timestamp(row["end_time"]).tz_localize("UTC"),
            "step_h": row["step_h"],
            "times": row["n_times"],
            "variables": ",".join(row["variables"]),
            "chunks": f"{row['chunks']['latitude']} x {row['chunks']['longitude']}",
            "files": len(row["files"]),
        }
    ]


@grid.command("list")
@format_option
@pass_app
def list_cmd(app: AppContext, fmt: str) -> None:
    """List the registered grids.

    \b
    Example:
      wxops grid list --format json
    """
    from wxops.grid.registry import list_grids

    emit(list_grids(app.store(read_only=True)), fmt)


@grid.command("info")
@click.argument("name")
@format_option
@pass_app
def info(app: AppContext, name: str, fmt: str) -> None:
    """A registered grid: span, step, size, variables (with source names and units), files.

    \b
    Example:
      wxops grid info erai
    """
    from wxops.grid.registry import grid_row

    row = grid_row(app.store(read_only=True), name)
    if fmt == "json":
        emit(row, fmt)
        return
    emit(_row_summary(row), fmt)
    if fmt == "table":
        click.echo()
        emit([{"variable": k, **v} for k, v in row["variables"].items()], fmt)
        click.echo()
        emit([{**f, "sha256": f["sha256"][:12]} for f in row["files"]], fmt)


# ---------------------------------------------------------------- shared run options

_run_options = [
    click.option(
        "--out",
        type=click.Path(dir_okay=True, path_type=Path),
        required=True,
        help="Result Dataset: FILE.nc (NetCDF) or FILE.zarr.",
    ),
    click.option(
        "--points",
        "points_file",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        help="Also write the points as a long table: FILE.csv or FILE.parquet.",
    ),
    click.option(
        "--workers",
        type=int,
        default=None,
        help="Workers of the local cluster [default: one per core].",
    ),
    click.option(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Use an existing dask cluster (e.g. tcp://10.0.0.5:8786) instead of a local one.",
    ),
    click.option(
        "--chunks",
        default=None,
        metavar="LAT,LON",
        help="Points per block [default: the grid's registered chunking].",
    ),
    click.option("--start", default=None, help="First time to use (UTC)."),
    click.option("--end", default=None, help="Last time to use (UTC)."),
    click.option(
        "--progress/--no-progress",
        default=None,
        help="dask's progress bar on stderr [default: when stderr is a terminal].",
    ),
]


def _check_out(out: Path, points: Path | None) -> None:
    if out.suffix not in (".nc", ".zarr"):
        raise InputError(f"--out {out}: write a .nc or .zarr file")
    if points is not None and points.suffix not in (".csv", ".parquet"):
        raise InputError(f"--points {points}: write a .csv or .parquet file")
    for p in (out, points):
        if p is not None and not p.resolve().parent.is_dir():
            raise InputError(
                f"{p}: cannot write, folder {str(p.resolve().parent)!r} does not exist"
            )


def _run(
    app: AppContext,
    name: str,
    analysis: str,
    params: dict[str, Any],
    key: dict[str, Any],
    *,
    out: Path,
    points_file: Path | None,
    workers,
    scheduler,
    chunks,
    start,
    end,
    progress,
    fmt: str,
) -> None:
    from wxops.grid.engine import assemble, make_client, run_grid
    from wxops.grid.registry import load_grid
    from wxops.grid.source import parse_chunks

    _check_out(out, points_file)
    store = app.store(read_only=True)
    src = load_grid(store, name, chunks=parse_chunks(chunks)).select_time(start, end)
    app.close()  # the run can take long: do not hold the store open
    show = sys.stderr.isatty() if progress is None else progress
    parts_root = out.with_name(out.name + ".parts")
    with make_client(workers, scheduler) as client:
        stats = run_grid(src, analysis, params, parts_root, client, progress=show, key_params=key)
    ds, points = assemble(src, analysis, key, stats.parts_dir)
    _write_dataset(ds, out)
    if points_file is not None:
        _write_points(points, points_file)
    click.echo(
        f"wrote {out}: {stats.n_points} points ({stats.n_sea} sea points computed now), "
        f"{stats.n_computed} blocks computed, {stats.n_reused} reused, {stats.wall_s:.1f} s "
        f"(block results in {stats.parts_dir})",
        err=True,
    )
    refused = points[points["status"] == "no_result"]
    if len(refused):
        share = (
            "every sea point"
            if not (points["status"].isin(["ok", "short_record"])).any()
            else f"{refused[['iy', 'ix']].drop_duplicates().shape[0]} sea points"
        )
        click.echo(
            f"warning: the site kernel refused {share} (no result there), e.g.: "
            f"{refused['message'].iloc[0]}",
            err=True,
        )
    if fmt == "csv":
        emit(points, fmt)
        return
    emit(
        summary(ds, analysis),
        fmt,
        title=f"grid {name!r}: {analysis} over "
        f"{int((ds['point_status'] != 1).sum())} sea points "
        f"(statistics across points)",
    )


def summary(ds, analysis: str) -> pd.DataFrame:
    """Across points, per combination of the result's own axes: points with a value, mean, min, max."""
    import numpy as np
    import pandas as pd

    from wxops.grid.analyses import ANALYSES

    an = ANALYSES[analysis]
    var = an.main if an.main in ds else next((v for v in ds.data_vars if ds[v].ndim > 2), None)
    if var is None:  # no point has a result
        return pd.DataFrame({"points": [0]})
    da = ds[var]
    flat = da.stack(point=("latitude", "longitude"))
    rows = []
    for sel in _combinations(ds, an.keys):
        x = flat.sel(sel).values
        ok = np.isfinite(x)
        rows.append(
            {
                **{k: v.item() if hasattr(v, "item") else v for k, v in sel.items()},
                "points": int(ok.sum()),
                f"{var}_mean": float(x[ok].mean()) if ok.any() else np.nan,
                f"{var}_min": float(x[ok].min()) if ok.any() else np.nan,
                f"{var}_max": float(x[ok].max()) if ok.any() else np.nan,
            }
        )
    return pd.DataFrame(rows)


def _combinations(ds, keys):
    import itertools

    axes = [[(k, v) for v in ds[k].values] for k in keys if k in ds.dims]
    for combo in itertools.product(*axes):
        yield dict(combo)


def _write_dataset(ds, out: Path) -> None:
    """NetCDF or Zarr, to a temporary name then renamed (never half a result under the real name)."""
    tmp = out.with_name(f".{out.name}.{uuid.uuid4().hex}.tmp")
    try:
        if out.suffix == ".zarr":
            # text labels as variable-length strings: Zarr v3 has no spec for fixed-width unicode
            text = {k: ds[k].astype(object) for k in ds.coords if ds[k].dtype.kind == "U"}
            ds.assign_coords(text).to_zarr(tmp, mode="w", consolidated=False)
            if out.exists():
                shutil.rmtree(out) if out.is_dir() else out.unlink()
        else:
            ds.to_netcdf(tmp)
        os.replace(tmp, out)
    except OSError as exc:
        raise InputError(f"{out}: cannot write the result: {exc.strerror or exc}") from None
    finally:
        if tmp.exists():
            shutil.rmtree(tmp) if tmp.is_dir() else tmp.unlink()


def _write_points(points: pd.DataFrame, path: Path) -> None:
    if path.suffix == ".parquet":
        points.to_parquet(path, index=False)
    else:
        points.to_csv(path, index=False)


def _file_key(paths) -> list[str]:
    """Content hashes of option files (limit tables, networks): the job key changes when they do."""
    out = []
    for p in paths:
        p = Path(p)
        out.append(hashlib.sha256(p.read_bytes()).hexdigest()[:16] if p.is_file() else str(p))
    return out


# ---------------------------------------------------------------- analyses


@grid.command("windows")
@click.argument("name")
@click.option("--hs", default=None, metavar="H", help="Hs limit [m]: the criterion hs < H.")
@click.option(
    "--criterion",
    multiple=True,
    metavar="EXPR",
    help="A criterion, e.g. 'hs < 2 and wind_speed < 12' (repeatable).",
)
@click.option(
    "--durations", required=True, metavar="D1,D2,...", help="Window lengths [h], e.g. 12,24,48."
)
@click.option(
    "--by",
    type=click.Choice(["all", "month", "season", "year"]),
    default="all",
    show_default=True,
    help="Periods: the whole record, calendar months, seasons or years.",
)
@click.option(
    "--season",
    "seasons",
    multiple=True,
    metavar="NAME=Mon-Mon",
    help="A season for --by season (repeatable; default DJF, MAM, JJA, SON).",
)
@click.option(
    "--max-gap",
    "max_gap_h",
    type=float,
    default=6.0,
    show_default=True,
    help="Fill gaps up to this many hours by linear interpolation [h].",
)
@apply_options(_run_options)
@format_option
@pass_app
def windows(
    app: AppContext,
    name: str,
    hs,
    criterion,
    durations,
    by,
    seasons,
    max_gap_h,
    out,
    points_file,
    workers,
    scheduler,
    chunks,
    start,
    end,
    progress,
    fmt,
) -> None:
    """Weather windows at every point (docs/methods.md 2.5): p_window, waits, n_windows per period.

    Same options and kernel as `wxops windows SITE`.

    \b
    Examples:
      wxops grid windows erai --hs 2 --durations 24,48 --by month --out w.nc
      wxops grid windows nsea --criterion 'hs < 1.5' --durations 24 --by month --out w.nc \\
          --points w.parquet --workers 8
    """
    from wxops.commands.persistence import _criteria
    from wxops.weather.windows import parse_durations

    crits = _criteria(hs, criterion)
    if hs is not None and len(crits) > 1:
        raise InputError(
            "windows takes one --hs limit; use --criterion several times for several criteria"
        )
    durs = parse_durations(durations)
    params = {
        "criteria": crits,
        "durations_h": durs,
        "by": by,
        "seasons": list(seasons) or None,
        "max_gap_h": max_gap_h,
    }
    _run(
        app,
        name,
        "windows",
        params,
        params,
        out=out,
        points_file=points_file,
        workers=workers,
        scheduler=scheduler,
        chunks=chunks,
        start=start,
        end=end,
        progress=progress,
        fmt=fmt,
    )


@grid.command("persistence")
@click.argument("name")
@click.option("--hs", default=None, metavar="H1,H2,...", help="Hs thresholds [m]: calm is hs < H.")
@click.option("--criterion", multiple=True, metavar="EXPR", help="A criterion (repeatable).")
@click.option(
    "--by",
    type=click.Choice(["all", "month", "season", "year"]),
    default="all",
    show_default=True,
    help="Periods: the whole record, calendar months, seasons or years.",
)
@click.option(
    "--season",
    "seasons",
    multiple=True,
    metavar="NAME=Mon-Mon",
    help="A season for --by season (repeatable).",
)
@click.option(
    "--mode",
    type=click.Choice(["samples", "interpolate"]),
    default="samples",
    show_default=True,
    help="Durations as n samples x dt, or between interpolated crossing times.",
)
@click.option(
    "--max-gap",
    "max_gap_h",
    type=float,
    default=6.0,
    show_default=True,
    help="Fill gaps up to this many hours [h].",
)
@click.option(
    "--weibull",
    type=click.Choice(["mle", "lsq", "censored"]),
    default="mle",
    show_default=True,
    help="Weibull fit of durations.",
)
@apply_options(_run_options)
@format_option
@pass_app
def persistence(
    app: AppContext,
    name: str,
    hs,
    criterion,
    by,
    seasons,
    mode,
    max_gap_h,
    weibull,
    out,
    points_file,
    workers,
    scheduler,
    chunks,
    start,
    end,
    progress,
    fmt,
) -> None:
    """Persistence statistics at every point (RP-H103 8.5.2, docs/methods.md 2): tau_c_h, Nc, Weibull fits.

    Same options and kernel as `wxops persistence SITE` (its CSV columns: wc_*/ws_* fits).

    \b
    Example:
      wxops grid persistence erai --hs 1.5,2 --out p.nc
    """
    from wxops.commands.persistence import _criteria

    crits = _criteria(hs, criterion)
    params = {
        "criteria": crits,
        "by": by,
        "seasons": list(seasons) or None,
        "mode": mode,
        "max_gap_h": max_gap_h,
        "weibull": weibull,
    }
    _run(
        app,
        name,
        "persistence",
        params,
        params,
        out=out,
        points_file=points_file,
        workers=workers,
        scheduler=scheduler,
        chunks=chunks,
        start=start,
        end=end,
        progress=progress,
        fmt=fmt,
    )


@grid.command("operability")
@click.argument("name")
@click.option(
    "--limit",
    "limit_files",
    multiple=True,
    required=True,
    metavar="FILE|VAR_max=V",
    help="Limiting-Hs table (CSV/TOML) or a limit such as wind_speed_max=15 (repeatable).",
)
@click.option("--combine", is_flag=True, help="Also all limits together (most restrictive).")
@click.option(
    "--by",
    type=click.Choice(["all", "month", "season", "year"]),
    default="month",
    show_default=True,
    help="Per calendar month, season or year (plus 'all').",
)
@click.option(
    "--method",
    type=click.Choice(["series", "scatter", "both"]),
    default="series",
    show_default=True,
    help="From the time series, the scatter diagram, or both.",
)
@click.option(
    "--cell",
    type=click.Choice(["centre", "conservative"]),
    default="centre",
    show_default=True,
    help="Scatter cell convention.",
)
@click.option("--hs-step", type=float, default=0.5, show_default=True, help="Scatter Hs bin [m].")
@click.option(
    "--t-step", type=float, default=1.0, show_default=True, help="Scatter period bin [s]."
)
@click.option(
    "--heading", "heading_deg", type=float, default=None, help="Vessel heading [deg from N]."
)
@click.option("--gamma", default=None, metavar="pm|auto|G", help="Spectrum for period conversions.")
@apply_options(_run_options)
@format_option
@pass_app
def operability(
    app: AppContext,
    name: str,
    limit_files,
    combine,
    by,
    method,
    cell,
    hs_step,
    t_step,
    heading_deg,
    gamma,
    out,
    points_file,
    workers,
    scheduler,
    chunks,
    start,
    end,
    progress,
    fmt,
) -> None:
    """Operability (fraction 0-1) at every point for limiting-Hs tables (docs/methods.md 5).

    Same options and kernel as `wxops operability SITE` (default --method series here).

    \b
    Example:
      wxops grid operability erai --limit data/examples/limit_crane_tip.csv --out op.nc
    """
    from wxops.commands.operability import _load_criteria, parse_gamma

    tables = _load_criteria(limit_files)
    crit = list(tables) + ([tables] if combine and len(tables) > 1 else [])
    params = {
        "limits": crit,
        "by": by,
        "method": method,
        "hs_step": hs_step,
        "t_step": t_step,
        "cell": cell,
        "heading_deg": heading_deg,
        "gamma": parse_gamma(gamma),
    }
    key = params | {"limits": _file_key(limit_files), "combine": combine}
    _run(
        app,
        name,
        "operability",
        params,
        key,
        out=out,
        points_file=points_file,
        workers=workers,
        scheduler=scheduler,
        chunks=chunks,
        start=start,
        end=end,
        progress=progress,
        fmt=fmt,
    )


@grid.command("simulate")
@click.argument("name")
@click.argument(
    "network_file", metavar="NETWORK.toml", type=click.Path(dir_okay=False, path_type=Path)
)
@click.option(
    "--starts",
    default="daily",
    show_default=True,
    help="daily (00:00 UTC), hourly (every step), or dates: 2000-05-01,2001-05-01T06.",
)
@click.option(
    "--by",
    type=click.Choice(["month", "week", "all"]),
    default="month",
    show_default=True,
    help="Start period the statistics are grouped by.",
)
@click.option(
    "--deadline-h",
    type=float,
    default=None,
    help="Also the probability of completing within this many hours.",
)
@click.option(
    "--alpha",
    "alpha_text",
    default=None,
    metavar="TABLE|NUMBER",
    help="Alpha factor on the start decision of continuous activities.",
)
@click.option("--start-months", default=None, metavar="MONTHS", help="Only starts in these months.")
@click.option(
    "--max-gap-h", type=float, default=6.0, show_default=True, help="Fill gaps up to this [h]."
)
@apply_options(_run_options)
@format_option
@pass_app
def simulate(
    app: AppContext,
    name: str,
    network_file: Path,
    starts,
    by,
    deadline_h,
    alpha_text,
    start_months,
    max_gap_h,
    out,
    points_file,
    workers,
    scheduler,
    chunks,
    start,
    end,
    progress,
    fmt,
) -> None:
    """An activity network simulated from every start at every point (RP-H103 8.5.3, docs/methods.md 6).

    Same options and kernel as `wxops simulate SITE NETWORK.toml`: per start
    period n, mean_h, p10_h .. p90_h, wow_*.

    \b
    Example:
      wxops grid simulate erai data/examples/network_module_lift.toml --by month --out s.nc
    """
    from wxops.activities import load_network
    from wxops.commands.activities import parse_alpha

    net = load_network(network_file)
    params = {
        "network": net,
        "starts": starts,
        "start_months": start_months,
        "by": by,
        "deadline_h": deadline_h,
        "alpha": parse_alpha(alpha_text),
        "max_gap_h": max_gap_h,
    }
    key = params | {"network": _file_key([network_file]), "alpha": alpha_text}
    _run(
        app,
        name,
        "simulate",
        params,
        key,
        out=out,
        points_file=points_file,
        workers=workers,
        scheduler=scheduler,
        chunks=chunks,
        start=start,
        end=end,
        progress=progress,
        fmt=fmt,
    )


# ---------------------------------------------------------------- maps


@grid.command("map")
@click.argument("result", type=click.Path(exists=True, path_type=Path))
@click.option("--var", "var", required=True, help="Result variable, e.g. wait_mean_h or p_window.")
@click.option(
    "--period", default=None, help="Period label (Jan .. Dec, a season, all) [default: the first]."
)
@click.option(
    "--sel",
    "sel",
    multiple=True,
    metavar="AXIS=VALUE",
    help="Other axes, e.g. --sel duration_h=24 --sel criterion='hs < 2' [default: the first].",
)
@click.option(
    "--duration", "duration_h", type=float, default=None, help="Shorthand for --sel duration_h=D."
)
@click.option(
    "--out",
    "png",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="PNG file [default: RESULT_VAR_PERIOD.png].",
)
@click.option(
    "--coastlines/--no-coastlines",
    default=True,
    show_default=True,
    help="Draw coastlines with cartopy when it works offline (else plain lat/lon axes).",
)
def map_cmd(
    result: Path,
    var: str,
    period: str | None,
    sel: tuple[str, ...],
    duration_h: float | None,
    png: Path | None,
    coastlines: bool,
) -> None:
    """A map (PNG) of one result variable for one period and duration/criterion/limit.

    \b
    Example:
      wxops grid map w.nc --var wait_mean_h --period Jan --duration 24 --out jan.png
    """
    from wxops.grid.maps import open_result, plot_map, select_field

    ds = open_result(result)
    chosen = dict(s.split("=", 1) for s in sel if "=" in s)
    bad = [s for s in sel if "=" not in s]
    if bad:
        raise click.BadParameter(f"{bad[0]!r}: expected AXIS=VALUE", param_hint="--sel")
    if duration_h is not None:
        chosen["duration_h"] = str(duration_h)
    if period is not None:
        chosen["period"] = period
    field, labels = select_field(ds, var, chosen)
    png = png or result.with_name(f"{result.stem}_{var}_{labels.get('period', 'all')}.png")
    if not png.resolve().parent.is_dir():
        raise InputError(
            f"{png}: cannot write, folder {str(png.resolve().parent)!r} does not exist"
        )
    land = ds["point_status"].values == 1 if "point_status" in ds else None
    how = plot_map(
        field, labels, png, title=ds.attrs.get("title", ""), coastlines=coastlines, land=land
    )
    click.echo(
        f"wrote {png} ({var}, {', '.join(f'{k}={v}' for k, v in labels.items())}; {how})", err=True
    )


COMMANDS: list[click.Command] = [grid]
