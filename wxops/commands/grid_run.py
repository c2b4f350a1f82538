"""What every grid analysis shares: its run options, the run on dask, and writing the result.

The analyses themselves (``wxops grid windows|persistence|operability|simulate``) are in
:mod:`wxops.commands.grid_analyses`; each parses the site command's own options and hands
the kernel's parameters to :func:`run` (docs/methods.md 12).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import click

from wxops.context import AppContext
from wxops.output import emit
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads inside the commands (`wxops --help` stays fast)
    import pandas as pd

    from wxops.grid.engine import Execution

__all__ = ["RUN_OPTIONS", "file_key", "month_notes", "run", "summary", "write_atomically"]


#: the options of a grid run (besides the site command's own): where it runs, what it writes
RUN_OPTIONS = [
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
        help="Run on a local cluster of this many workers; 0: in this process, no cluster "
        "[default: in this process, unless the blocks' measured time projects more work than "
        "a local cluster of one worker per core wins back (about 50 CPU s on 2 cores, 10 on "
        "8); then the blocks left go to such a cluster].",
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
    click.option(
        "--progress/--no-progress",
        default=None,
        help="Progress on stderr: dask's bar on a terminal, else a line every 10 % or 30 s "
        "[default: on; --no-progress: none].",
    ),
]


#: what :func:`run` takes from a command's option values (the rest go to the kernel)
_RUN_KEYS = {
    "out",
    "points_file",
    "workers",
    "scheduler",
    "chunks",
    "progress",
    "start",
    "end",
    "fmt",
}


def month_notes(params: dict[str, Any], times) -> list[str]:
    """A warning per month range (``--start-months``, ``--season NAME=Mon-Mon``) that takes in
    months the grid has no data in: the range is the whole range (``June-September`` is June,
    July, August and September), but a record of June and September gives no result for July
    and August, and that is said, not left to be read off the periods of the result."""
    if not params.get("start_months") and not params.get("seasons"):
        return []
    from wxops.weather.seasons import MONTHS, parse_season

    have = {int(m) for m in times.month.unique()}
    ranges = []
    if params.get("start_months"):
        from wxops.activities.starts import parse_months  # (simulate has loaded activities)

        ranges.append(
            (f"--start-months {params['start_months']}", parse_months(params["start_months"]))
        )
    for spec in params.get("seasons") or []:
        if isinstance(spec, str):
            ranges.append((f"--season {spec}", list(parse_season(spec).months)))
    out = []
    for what, months in ranges:
        missing = [m for m in months if m not in have]
        if missing:
            out.append(
                f"warning: {what} covers {', '.join(MONTHS[m - 1] for m in months)}; the grid has "
                f"no data in {', '.join(MONTHS[m - 1] for m in missing)} (it covers "
                f"{', '.join(MONTHS[m - 1] for m in sorted(have))}): no result there"
            )
    return out


def _execution(workers: int | None, scheduler: str | None) -> Execution:
    """Where the blocks run: ``--scheduler`` or ``--workers N``: that cluster; ``--workers 0``:
    this process; neither: ``auto`` (this process unless the first block projects the run
    past :data:`wxops.grid.engine.CLUSTER_PAYS_S`; one core has nothing to gain from a cluster).
    """
    if workers is not None and workers < 0:
        raise InputError(f"--workers {workers}: 0 (this process) or more")
    if workers == 0:
        if scheduler is not None:
            raise InputError("--workers 0 runs in this process: give it or --scheduler, not both")
        return "process"
    if scheduler is not None or workers is not None:
        return "cluster"
    return "auto" if (os.cpu_count() or 1) > 1 else "process"


def _where(stats) -> str:
    """Where the blocks ran, for the summary line (nothing when none was computed)."""
    from wxops.grid.engine import CLUSTER_PAYS_S

    if not stats.n_computed:
        return ""
    if stats.estimate_s is None:
        return " in this process" if stats.execution.endswith("process") else " on the cluster"
    if stats.execution.endswith("process"):
        return (
            f" in this process (auto: the blocks left were projected at {stats.estimate_s:.0f} s "
            f"here, <= {CLUSTER_PAYS_S:.0f} s, from which a local cluster pays)"
        )
    return (
        f", {stats.execution.split(': ', 1)[-1]} (auto: the blocks left were projected at "
        f"{stats.estimate_s:.0f} s here, > {CLUSTER_PAYS_S:.0f} s, from which a local cluster pays)"
    )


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


def run(
    app: AppContext,
    name: str,
    analysis: str,
    params: dict[str, Any],
    key: dict[str, Any],
    opts: dict[str, Any],
) -> None:
    """Run ``analysis`` with the kernel's ``params`` over grid ``name``; write and print the result.

    ``key`` identifies the parameters in the job key (option texts, file hashes); ``opts``
    are the command's remaining option values: :data:`RUN_OPTIONS`, ``--start``/``--end``
    and ``--format``.
    """
    from wxops.grid.engine import assemble, make_client, run_grid
    from wxops.grid.registry import load_grid
    from wxops.grid.source import parse_chunks

    unused = set(opts) - _RUN_KEYS
    if unused:  # a site option the grid command neither passes to the kernel nor refuses
        raise RuntimeError(
            f"grid {analysis}: options {sorted(unused)} reach no kernel parameter; pass them "
            "on or refuse them (a Param.grid reason, wxops.commands.grid_analyses.FACE_REFUSED)"
        )
    out, points_file, fmt = opts["out"], opts["points_file"], opts["fmt"]
    start, end, progress = opts.get("start"), opts.get("end"), opts["progress"]
    _check_out(out, points_file)
    store = app.store(read_only=True)
    src = load_grid(store, name, chunks=parse_chunks(opts["chunks"])).select_time(start, end)
    app.close()  # the run can take long: do not hold the store open
    for line in month_notes(params, src.times):
        click.echo(line, err=True)
    # a terminal gets dask's bar, a log a line every 10 % or 30 s; --no-progress neither
    show: bool | Literal["lines"] = (
        ("lines" if not sys.stderr.isatty() else True) if progress is None else bool(progress)
    )
    parts_root = out.with_name(out.name + ".parts")

    workers, scheduler = opts["workers"], opts["scheduler"]
    execution = _execution(workers, scheduler)

    def cluster():  # started by run_grid only if blocks are given to it
        return make_client(workers, scheduler)

    stats = run_grid(
        src,
        analysis,
        params,
        parts_root,
        None if execution == "process" else cluster,
        execution=execution,
        progress=show,
        key_params=key,
    )
    ds, points = assemble(src, analysis, key, stats.parts_dir)
    _write_dataset(ds, out)
    if points_file is not None:
        _write_points(points, points_file)
    click.echo(
        f"wrote {out}: {stats.n_points} points ({stats.n_sea} sea points computed now), "
        f"{stats.n_computed} blocks computed, {stats.n_reused} reused, {stats.wall_s:.1f} s"
        f"{_where(stats)} (block results in {stats.parts_dir})",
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


def write_atomically(target: Path, write) -> None:
    """``write(tmp)`` to a temporary name beside ``target``, then renamed onto it.

    Never half a result under the real name; a folder (Zarr) already there is replaced.
    """
    tmp = target.with_name(f".{target.name}.{uuid.uuid4().hex}.tmp")
    try:
        write(tmp)
        if tmp.is_dir() and target.exists():  # a folder cannot be renamed onto another
            shutil.rmtree(target) if target.is_dir() else target.unlink()
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp) if tmp.is_dir() else tmp.unlink()


def _write_dataset(ds, out: Path) -> None:
    """The result as NetCDF or Zarr (by suffix), written atomically."""

    def write(tmp: Path) -> None:
        if out.suffix == ".zarr":
            # text labels as variable-length strings: Zarr v3 has no spec for fixed-width unicode
            text = {k: ds[k].astype(object) for k in ds.coords if ds[k].dtype.kind == "U"}
            ds.assign_coords(text).to_zarr(tmp, mode="w", consolidated=False)
        else:
            from wxops.grid.engine import without_distributed_lookup

            with without_distributed_lookup():  # xarray's scheduler probe: 0.5-1 s of import
                ds.to_netcdf(tmp)

    try:
        write_atomically(out, write)
    except OSError as exc:
        raise InputError(f"{out}: cannot write the result: {exc.strerror or exc}") from None


def _write_points(points: pd.DataFrame, path: Path) -> None:
    if path.suffix == ".parquet":
        points.to_parquet(path, index=False)
    else:
        points.to_csv(path, index=False)


def file_key(paths) -> list[str]:
    """Content hashes of option files (limit tables, networks): the job key changes when they do."""
    out = []
    for p in paths:
        p = Path(p)
        out.append(hashlib.sha256(p.read_bytes()).hexdigest()[:16] if p.is_file() else str(p))
    return out
