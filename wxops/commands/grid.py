"""Regional screening commands: ``wxops grid add|list|info|windows|persistence|operability|simulate|map``.

Every site statistic over every point of a gridded hindcast (docs/methods.md 12), on
dask.distributed: the same options and the same kernels as the site commands,
results as a CF NetCDF/Zarr Dataset (``--out``) and a long table of the points
(``--points``, or ``--format csv`` on stdout).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from wxops.commands.grid_analyses import ANALYSIS_COMMANDS
from wxops.commands.grid_run import write_atomically
from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option
from wxops.weather.errors import InputError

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
    Runs in this process unless the blocks' measured time projects more work than
    a LocalCluster of one worker per core wins back (about 50 CPU seconds on 2
    cores), then on such a cluster; --workers N
    asks for N workers, --workers 0 for this process, --scheduler tcp://host:8786
    for an existing dask cluster. Results are written per block: a re-run after
    an interruption computes only the missing blocks.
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
    from wxops.grid.source import open_netcdf_files

    if target.exists():
        raise InputError(f"{target}: exists; remove it or choose another --zarr path")
    ds = open_netcdf_files(paths)
    keep = list(src.raw)
    cy, cx = src.chunks[0][0], src.chunks[1][0]
    out = ds[keep]
    dims = out[keep[0]].dims
    out = out.chunk({dims[0]: -1, dims[1]: cy, dims[2]: cx})
    for v in out.variables:
        out[v].encoding = {}
    write_atomically(target, lambda tmp: out.to_zarr(tmp, mode="w", consolidated=False))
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


for _command in ANALYSIS_COMMANDS:  # windows, persistence, operability, simulate
    grid.add_command(_command)

COMMANDS: list[click.Command] = [grid]
