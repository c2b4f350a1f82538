"""The grid engine: the site kernels per block of points on dask.distributed (docs/methods.md 12).

One task per spatial block (the whole time axis of its points): it reads the
block through the lazy graph (xarray/dask, or a synthetic generator), builds
each point's series as a site would see it (:func:`wxops.grid.source.point_frame`)
and calls the site kernel on it (:mod:`wxops.grid.analyses`). Land and
all-missing points give missing results; a kernel that refuses a point's
series (too short, no complete event) gives missing results and a flag.

Results are written per block, atomically (a temporary file renamed into
place), under a folder keyed by the job (grid, analysis, parameters,
chunking), so a run that is interrupted (a worker killed, the client
stopped) keeps every finished block and a re-run computes only the missing
ones. Lost workers are the scheduler's business: their tasks are re-run on
the remaining workers (``distributed.scheduler.allowed-failures``); when a
block keeps killing workers the run stops with a :class:`GridRunError`.

Memory per worker is bounded by the chunking (one block's raw values plus one
point's kernel arrays), not by the grid size.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import sys
import threading
import time
import uuid
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd

from wxops.grid.analyses import ANALYSES, BASIS, Analysis, numeric_columns
from wxops.grid.source import Converter, GridSource, PointFrames
from wxops.weather.errors import DataError, InputError, WxopsError, WxopsWarning
from wxops.weather.seasons import MONTHS

__all__ = [
    "MMAP_THRESHOLD_BYTES",
    "SHORT_YEARS",
    "STATUS",
    "CLUSTER_CPU_FACTOR",
    "CLUSTER_PAYS_S",
    "CLUSTER_START_S",
    "Execution",
    "GridRunError",
    "RunStats",
    "assemble",
    "cluster_pays_s",
    "job_key",
    "make_client",
    "worker_environ",
    "run_grid",
]

#: per-point flag values (CF ``flag_values`` / ``flag_meanings``)
STATUS = {0: "ok", 1: "no_data", 2: "no_result", 3: "short_record"}
#: usable years below which a computed point is flagged ``short_record`` (RP-H103 8.3.4)
SHORT_YEARS = 5.0


class GridRunError(WxopsError):
    """A grid run that could not finish (workers lost, cluster gone); finished blocks are kept."""


@dataclass(frozen=True)
class _Context:
    """What every block task needs besides its raw values (shared once in the graph)."""

    name: str
    times: pd.DatetimeIndex
    step: pd.Timedelta
    converter: Converter
    analysis: str
    params: dict[str, Any]


@dataclass(frozen=True)
class _Block:
    by: int
    bx: int
    i0: int
    j0: int
    lats: np.ndarray
    lons: np.ndarray
    path: str


@dataclass
class RunStats:
    """What a run did: blocks computed and reused, points, seconds (wall, in tasks, CPU in tasks, in kernels)."""

    parts_dir: Path
    n_blocks: int
    n_computed: int = 0
    n_reused: int = 0
    n_points: int = 0
    n_sea: int = 0
    wall_s: float = 0.0
    kernel_s: float = 0.0
    task_s: float = 0.0
    task_cpu_s: float = 0.0
    computed: list[tuple[int, int]] = field(default_factory=list)
    #: where the blocks ran (``process``, ``cluster``, or ``auto: ...``); empty: none computed
    execution: str = ""
    #: ``auto``: the projected in-process seconds of the blocks after the first [s]
    estimate_s: float | None = None


def job_key(source: GridSource, analysis: str, params: dict[str, Any]) -> str:
    """A short hash of everything that determines a run's blocks (so stale parts are never reused)."""
    spec = {
        "grid": source.name,
        "analysis": analysis,
        "params": params,
        "chunks": source.chunks,
        "shape": source.shape,
        "times": [str(source.times[0]), str(source.times[-1]), source.times.size],
        "variables": source.variables,
    }
    text = json.dumps(spec, sort_keys=True, default=_jsonable)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _jsonable(obj: Any) -> Any:
    if hasattr(obj, "__dataclass_fields__"):
        return {k: getattr(obj, k) for k in obj.__dataclass_fields__}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return repr(obj)


def _block_path(parts_dir: Path, by: int, bx: int) -> Path:
    return parts_dir / f"block_{by:05d}_{bx:05d}.parquet"


def _write_atomic(df: pd.DataFrame, path: Path) -> None:
    """Parquet to a temporary name in the same folder, then renamed: readers never see half a file."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        df.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _run_block(raw: dict[str, np.ndarray], ctx: _Context, block: _Block) -> dict[str, Any]:
    """Compute one block's points and write its part file; returns counts and seconds."""
    t0, c0 = time.perf_counter(), time.process_time()
    analysis = ANALYSES[ctx.analysis]
    # (time, y, x) -> (y, x, time) once per block: each point's series is then one contiguous row
    canon = {
        v: np.ascontiguousarray(np.moveaxis(a, 0, -1))
        for v, a in ctx.converter.canonical(raw).items()
    }
    ny, nx = block.lats.size, block.lons.size
    frames = PointFrames(ctx.times, step=ctx.step, source=ctx.converter.source)
    tables, heads, rows_of = [], [], []
    kernel_s = 0.0
    n_sea = 0
    for i in range(ny):
        for j in range(nx):
            data = {v: a[i, j] for v, a in canon.items()}
            attrs = {
                "site": f"{ctx.name}[{block.i0 + i},{block.j0 + j}]",
                "dataset": ctx.name,
                "kind": "hindcast",
                "issued": None,
                "lat": float(block.lats[i]),
                "lon": float(block.lons[j]),
            }
            head = {"iy": block.i0 + i, "ix": block.j0 + j, "status": 1, "message": ""}
            frame = frames.frame(data, attrs)
            if frame is not None:
                n_sea += 1
                k0 = time.perf_counter()
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", WxopsWarning)
                        table = analysis.run(frame, **ctx.params)
                except WxopsError as exc:  # the kernel refuses this point's series (as for a site)
                    head |= {"status": 2, "message": str(exc)}
                else:
                    years = float(table["data_years"].iloc[0]) if "data_years" in table else np.inf
                    head["status"] = 3 if years < SHORT_YEARS else 0
                    tables.append(table)
                    rows_of.append((head["iy"], head["ix"], len(table)))
                kernel_s += time.perf_counter() - k0
            heads.append(head)
    status = pd.DataFrame(heads)
    if tables:
        res = pd.concat(tables, ignore_index=True)
        # the point's indices once for the whole block (a per-point assign was a copy per point)
        iy, ix, n = (np.array(c, dtype=np.int64) for c in zip(*rows_of, strict=True))
        res["iy"] = np.repeat(iy, n)
        res["ix"] = np.repeat(ix, n)
        res.attrs = {}  # the kernels' attrs: copied on every column access, and not kept
        numeric = set(numeric_columns(res, analysis.keys))  # once, not once per column
        res = res.drop(
            columns=[
                c
                for c in res.columns
                if c not in analysis.keys and c not in ("iy", "ix") and c not in numeric
            ]
        )
        out = status.merge(res, on=["iy", "ix"], how="left")
    else:
        out = status
    _write_atomic(out, Path(block.path))
    return {
        "block": (block.by, block.bx),
        "n_points": ny * nx,
        "n_sea": n_sea,
        "kernel_s": kernel_s,
        "task_s": time.perf_counter() - t0,
        "task_cpu_s": time.process_time() - c0,
    }


def check_params(source: GridSource, analysis: str, params: dict[str, Any]) -> None:
    """Fail at the boundary (bad criterion, unknown variable) before any block runs."""
    if analysis not in ANALYSES:
        raise InputError(f"unknown grid analysis {analysis!r}: one of {', '.join(ANALYSES)}")
    crits = params.get("criteria")
    if crits is not None:
        from wxops.weather.periods import criteria_list  # (not via persistence: a second to import)

        probe = pd.DataFrame(columns=source.variables)
        try:
            criteria_list(probe, crits)
        except DataError as exc:
            raise InputError(
                f"grid {source.name!r} (variables {', '.join(source.variables)}): {exc}"
            ) from None


#: how a run computes its blocks: ``process`` in this process (dask's synchronous scheduler),
#: ``cluster`` on the client, ``auto`` by the measured time of the first block (see run_grid)
Execution = Literal["auto", "process", "cluster"]

#: wall time a local cluster costs before and after its work: start, the workers' imports, stop
#: [s]. Measured with benchmarks/compare/grid.py on 2 shared cores: start + stop alone 2.8-4.6 s
#: at load 3-6 and 7-16 s at load 9-15, the workers' first imports on top.
CLUSTER_START_S = 8.0
#: CPU time of a cluster run over the CPU time of the same blocks in this process [-]: the
#: workers' tasks plus the client's and scheduler's share. Measured (compare/grid.py
#: --synthetic 40,3; 1,600 points x 3 years): (31.4 s in tasks + 7.3 s here) / 23.0 s = 1.68.
CLUSTER_CPU_FACTOR = 1.7


def cluster_pays_s(workers: int) -> float:
    """CPU seconds of in-process work from which a local cluster of ``workers`` is faster [s].

    In process the work ``W`` takes ``W``; on the cluster :data:`CLUSTER_START_S` plus
    ``CLUSTER_CPU_FACTOR * W / workers``. Equal at ``W = start / (1 - factor / workers)``;
    infinite when ``workers <= factor`` (the cluster's own CPU eats what it parallelises):
    about 53 s on 2 cores, 14 s on 4, 10 s on 8.
    """
    share = 1.0 - CLUSTER_CPU_FACTOR / max(1, workers)
    return CLUSTER_START_S / share if share > 0 else math.inf


#: ``auto``: the blocks left go to a local cluster (one worker per core) when doing them in this
#: process is projected to take more CPU time than this [s]. On the machine measured (2 cores)
#: the cluster was behind at every size of benchmarks/compare/grid.py, up to the whole
#: ERA-Interim grid (3,434 sea points, 15-24 CPU s: 24 s on the cluster against 16 s here at
#: load 4, 124 s against 67 s at load 12) and a synthetic 1,600 points x 3 years (23 CPU s:
#: 211 s against 139 s at load 15).
CLUSTER_PAYS_S = cluster_pays_s(os.cpu_count() or 1)


@contextlib.contextmanager
def without_distributed_lookup() -> Iterator[None]:
    """A block in which importing ``distributed`` fails, when it is not imported yet.

    ``xarray.Dataset.to_netcdf`` asks dask which scheduler runs (to pick its file lock and
    whether to close the file between writes) by importing ``dask.distributed``: 0.5-1 s CPU a
    small grid's whole process paid for nothing (issue 25). Before ``distributed`` is imported
    no client can exist in this process, so the answer is the one the import would find (no
    client: the threaded lock, no autoclose) and the same file is written. Once imported (a
    run on the cluster), nothing changes.
    """
    names = ("distributed", "dask.distributed")
    # only while this is the process's one thread: another thread (a service job) importing
    # distributed inside the block would fail
    if any(n in sys.modules for n in names) or threading.active_count() > 1:
        yield
        return
    for n in names:
        sys.modules[n] = None  # type: ignore[assignment]  # import raises ImportError
    try:
        yield
    finally:
        for n in names:
            if sys.modules.get(n, 0) is None:
                del sys.modules[n]


def run_grid(
    source: GridSource,
    analysis: str,
    params: dict[str, Any],
    parts_root: Path,
    client: Any = None,
    *,
    execution: Execution | None = None,
    progress: bool | Literal["lines"] = False,
    key_params: dict[str, Any] | None = None,
) -> RunStats:
    """Run ``analysis`` over every point of ``source``, one task per block.

    Parameters
    ----------
    source : the grid (lazy).
    analysis : a key of :data:`wxops.grid.analyses.ANALYSES`.
    params : the kernel's keyword arguments (the site command's options).
    parts_root : folder for the per-block results; the run uses ``parts_root/<job key>``.
    client : a :class:`distributed.Client`, or a function of no arguments returning a context
        manager that gives one (:func:`make_client`): then the cluster starts only when
        blocks are given to it (a re-run whose blocks are all present starts none); ``None``:
        no cluster, every block in this process.
    execution : ``"process"``: every block in this process, with dask's synchronous scheduler
        (no cluster started); ``"cluster"``: every block on ``client``; ``"auto"``: the first
        block left runs in this process and is timed, and the others follow it here when
        their projected time (that block's seconds per point x the points left) is at most
        :data:`CLUSTER_PAYS_S`, else they go to ``client``. The block's function is the same
        everywhere: where a block runs never changes a number. Default: ``"cluster"`` with a
        client, ``"process"`` without.
    progress : ``True``: dask's progress bar on stderr (for a terminal); ``"lines"``: a line
        on stderr at every further 10 % of the blocks and at least every 30 s (for a log: a
        long run is never silent); ``False``: nothing.
    key_params : what identifies the parameters in the job key when ``params``
        holds objects (loaded tables): the option texts and file hashes.

    Returns
    -------
    :class:`RunStats`; the blocks are in ``stats.parts_dir`` (see :func:`assemble`).
    """
    import dask

    how = execution or ("process" if client is None else "cluster")
    if how not in ("auto", "process", "cluster"):
        raise InputError(f"execution {how!r}: one of auto, process, cluster")
    if client is None and how == "cluster":
        raise InputError("execution 'cluster' needs a client or a cluster factory")
    check_params(source, analysis, params)
    parts_dir = Path(parts_root) / job_key(
        source, analysis, params if key_params is None else key_params
    )
    parts_dir.mkdir(parents=True, exist_ok=True)
    (parts_dir / "job.json").write_text(
        json.dumps(
            {
                "grid": source.name,
                "analysis": analysis,
                "params": key_params or params,
                "chunks": source.chunks,
            },
            default=_jsonable,
            indent=1,
        )
    )
    cy, cx = source.chunks
    y0 = np.concatenate([[0], np.cumsum(cy)])
    x0 = np.concatenate([[0], np.cumsum(cx)])
    stats = RunStats(parts_dir, n_blocks=len(cy) * len(cx))
    t0 = time.perf_counter()
    ctx = _Context(source.name, source.times, source.step, source.converter, analysis, params)
    ctx_d = dask.delayed(ctx, pure=True, traverse=False)
    pieces = {c: a.to_delayed() for c, a in source.raw.items()}
    tasks, sizes, paths = [], [], []
    for by in range(len(cy)):
        for bx in range(len(cx)):
            path = _block_path(parts_dir, by, bx)
            if path.exists():
                stats.n_reused += 1
                continue
            block = _Block(
                by,
                bx,
                int(y0[by]),
                int(x0[bx]),
                source.latitude[y0[by] : y0[by + 1]],
                source.longitude[x0[bx] : x0[bx + 1]],
                str(path),
            )
            raw = {c: p[0, by, bx] for c, p in pieces.items()}
            tasks.append(
                dask.delayed(_run_block, pure=False)(
                    raw, ctx_d, block, dask_key_name=f"grid-block-{by}-{bx}-{uuid.uuid4().hex[:8]}"
                )
            )
            sizes.append(int(cy[by]) * int(cx[bx]))
            paths.append(path)
    if tasks:
        with _progress_lines(len(tasks), t0, progress == "lines") as lines:
            probe = _Probe(tasks, sizes, stats) if how == "auto" else None
            if how in ("auto", "process"):
                _compute_here(tasks, stats, parts_dir, progress is True, lines, probe)
                stats.execution = probe.where if probe is not None else "process"
                # what the probe handed over: the blocks not yet written
                tasks = [t for t, f in zip(tasks, paths, strict=True) if not f.exists()]
            else:
                stats.execution = "cluster"
            if tasks and (how == "cluster" or (probe is not None and probe.handed)):
                with contextlib.ExitStack() as stack:
                    if not hasattr(client, "compute"):  # a factory: start the cluster now
                        client = stack.enter_context(client())
                    _compute(client, tasks, stats, parts_dir, progress, lines)
    stats.wall_s = time.perf_counter() - t0
    stats.n_points = int(np.prod(source.shape))
    return stats


#: ``auto``: after the first block (which pays the imports and the first read), blocks in
#: process are timed until they add up to this much CPU time [s]; the rest is projected from them
PROBE_S = 0.5


class _HandOver(Exception):
    """Raised from the in-process run's callback: the blocks left go to the cluster."""


class _Probe:
    """``auto``: where the blocks left run, from the in-process time of the blocks done so far.

    The blocks start in this process (one graph, in dask's order). The first block to finish
    is not counted: it pays this process's one-off costs (the kernels' imports, opening the
    files). From there the blocks are timed until :data:`PROBE_S` of them are done, and the
    in-process time of the rest is projected from their seconds per point: past
    :data:`CLUSTER_PAYS_S` the in-process run stops (:class:`_HandOver`) and the blocks not
    yet written go to the cluster; else the run stays here to the end.
    """

    def __init__(self, tasks: list[Any], sizes: list[int], stats: RunStats):
        self.size = {t.key: n for t, n in zip(tasks, sizes, strict=True)}
        self.left = sum(sizes)
        self.stats = stats
        self.first: float | None = None
        self.warm_pts, self.n_done = 0, 0
        self.decided = self.handed = False
        self.where = "auto: every block in process"

    def block_done(self, key: Any) -> None:
        # CPU seconds of this process (the synchronous scheduler runs here): the work, whatever
        # else the machine is doing; wall time under another load would send small grids to
        # a cluster that the same load makes slower still
        now = time.process_time()
        self.left -= self.size.get(key, 0)
        self.n_done += 1
        if self.decided:
            return
        if self.first is None:
            self.first = now
            return
        self.warm_pts += self.size.get(key, 0)
        warm_s = now - self.first
        est = warm_s / max(1, self.warm_pts) * self.left
        self.stats.estimate_s = est
        if est > CLUSTER_PAYS_S and self.left:
            self.decided = self.handed = True
            self.where = f"auto: {self.n_done} blocks in process, the rest on the cluster"
            raise _HandOver
        if warm_s >= PROBE_S or not self.left:
            self.decided = True


#: progress lines (``progress="lines"``): one at every further share of the blocks [-] ...
PROGRESS_SHARE = 0.10
#: ... and one whenever this long has passed without one [s]
PROGRESS_EVERY_S = 30.0


class _Lines:
    """Progress lines on stderr: at every further :data:`PROGRESS_SHARE` of the blocks, and
    every :data:`PROGRESS_EVERY_S` without one (from a timer thread: a block that takes
    minutes does not silence the log)."""

    def __init__(self, n: int, t0: float, on: bool):
        import threading

        self.n, self.t0, self.on = n, t0, on
        self.done, self.shown, self.last = 0, 0.0, time.perf_counter()
        self.lock = threading.Lock()
        self.stop = threading.Event()

    def _print(self, now: float) -> None:
        self.last = now
        print(
            f"grid: {self.done}/{self.n} blocks ({100 * self.done / self.n:.0f} %), "
            f"{now - self.t0:.0f} s",
            file=sys.stderr,
            flush=True,
        )

    def block_done(self) -> None:
        with self.lock:
            self.done += 1
            if not self.on:
                return
            share = self.done / self.n
            if self.done == self.n or share >= self.shown + PROGRESS_SHARE:
                self.shown = share
                self._print(time.perf_counter())

    def tick(self) -> None:
        """Timer thread: a line when :data:`PROGRESS_EVERY_S` have passed without one."""
        while not self.stop.wait(min(1.0, PROGRESS_EVERY_S / 4)):
            with self.lock:
                now = time.perf_counter()
                if now - self.last >= PROGRESS_EVERY_S and self.done < self.n:
                    self._print(now)


@contextlib.contextmanager
def _progress_lines(n: int, t0: float, on: bool) -> Iterator[_Lines]:
    """A :class:`_Lines` for ``n`` blocks; its timer thread runs while the context is open."""
    import threading

    lines = _Lines(n, t0, on)
    timer = threading.Thread(target=lines.tick, daemon=True) if on else None
    if timer is not None:
        timer.start()
    try:
        yield lines
    finally:
        lines.stop.set()
        if timer is not None:
            timer.join()


def _add(stats: RunStats, r: dict[str, Any]) -> None:
    stats.n_computed += 1
    stats.computed.append(tuple(r["block"]))
    stats.kernel_s += r["kernel_s"]
    stats.n_sea += r["n_sea"]
    stats.task_s += r["task_s"]
    stats.task_cpu_s += r["task_cpu_s"]


def _compute_here(
    tasks: list[Any],
    stats: RunStats,
    parts_dir: Path,
    bar: bool,
    lines: _Lines,
    probe: _Probe | None = None,
) -> None:
    """The blocks' tasks in this process, one after another (dask's synchronous scheduler).

    One graph for all of them: a file chunk read for several blocks is read once. A block
    that raises stops the run (as on a cluster); the blocks written before it are kept.
    With ``probe``, the run may stop early to hand the blocks left to the cluster.
    """
    import dask
    from dask.callbacks import Callback
    from dask.local import get_sync

    class _Blocks(Callback):
        def _posttask(self, key, result, dsk, state, worker_id):
            if isinstance(key, str) and key.startswith("grid-block-"):
                _add(stats, result)
                lines.block_done()
                if probe is not None:
                    probe.block_done(key)

    with contextlib.ExitStack() as stack:
        stack.enter_context(_Blocks())
        if bar:  # a terminal: dask's own bar, on stderr (stdout may be --format csv)
            from dask.diagnostics import ProgressBar

            stack.enter_context(ProgressBar(out=sys.stderr))
        try:
            # the synchronous scheduler itself, not its name: by name, dask imports distributed
            # to look for a client (most of a second)
            dask.compute(*tasks, scheduler=get_sync)
        except _HandOver:
            return
        except WxopsError:
            raise
        except Exception as exc:
            raise GridRunError(_failure_text(exc, None, len(tasks), parts_dir)) from None


def _compute(
    client: Any,
    tasks: list[Any],
    stats: RunStats,
    parts_dir: Path,
    progress: bool | Literal["lines"],
    lines: _Lines,
) -> None:
    """Compute the blocks' tasks on ``client``; their figures into ``stats``."""
    from distributed import KilledWorker, as_completed, wait

    futures = client.compute(tasks)
    try:
        if progress == "lines":
            for _ in as_completed(futures):
                lines.block_done()
        elif progress:
            from distributed import progress as dask_progress

            with contextlib.redirect_stdout(sys.stderr):  # the bar must not mix into --format csv
                dask_progress(futures, notebook=False)
        wait(futures)
        done = client.gather(futures, errors="skip")
        failed = [f for f in futures if f.status != "finished"]
        if failed:
            exc = failed[0].exception()
            raise GridRunError(_failure_text(exc, len(failed), len(futures), parts_dir))
    except KilledWorker as exc:
        raise GridRunError(_failure_text(exc, None, len(futures), parts_dir)) from None
    except (OSError, TimeoutError) as exc:
        raise GridRunError(
            f"the cluster was lost during the grid run ({exc}); finished blocks "
            f"are kept in {parts_dir}: run the command again to compute the rest"
        ) from None
    finally:
        # release every key of this run, erred ones included: a re-run with the same input
        # keys must not inherit a "lost" state from this one
        client.cancel(futures, force=True)
    for r in done:
        _add(stats, r)


def _failure_text(exc: BaseException | None, n_failed: int | None, n: int, parts_dir: Path) -> str:
    from distributed import KilledWorker

    what = f"{n_failed} of {n} blocks failed" if n_failed else f"blocks of {n} failed"
    if isinstance(exc, KilledWorker):
        why = "workers died while computing them (out of memory? killed?)"
    elif isinstance(exc, WxopsError):
        return str(exc)
    else:
        why = f"{type(exc).__name__}: {exc}"
    return (
        f"grid run stopped: {what}: {why}; finished blocks are kept in {parts_dir}: "
        "run the command again to compute only the missing ones"
    )


def _period_order(labels: list[str]) -> list[str]:
    """Periods as the site commands print them: Jan..Dec, seasons, years, then ``all``."""

    def rank(p: str) -> tuple:
        if p in MONTHS:
            return (0, MONTHS.index(p), "")
        if p.isdigit():
            return (2, int(p), "")
        if p == "all":
            return (3, 0, "")
        return (1, 0, "")  # seasons keep their order of appearance (stable sort)

    return sorted(labels, key=rank)


def _units(name: str) -> str:
    if name.endswith("_h"):
        return "h"
    if name.endswith("_m"):
        return "m"
    if name.endswith("_deg"):
        return "degree"
    return "1"


def read_parts(parts_dir: Path) -> pd.DataFrame:
    """Every finished block of a run, concatenated (rows: point x keys)."""
    files = sorted(Path(parts_dir).glob("block_*.parquet"))
    if not files:
        raise DataError(f"{parts_dir}: no finished block")
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


def assemble(source: GridSource, analysis: str, params: dict[str, Any], parts_dir: Path):
    """The run's blocks as one CF xarray Dataset ``(keys..., latitude, longitude)`` and the long points table.

    ``params`` are recorded in the ``parameters`` attribute (JSON). Variables are the site
    command's numeric fields; ``point_status`` flags
    each point (:data:`STATUS`); the data basis (:data:`wxops.grid.analyses.BASIS`)
    is given per point.
    """
    import xarray as xr

    an: Analysis = ANALYSES[analysis]
    long = read_parts(parts_dir)
    ny, nx = source.shape
    have = long[long["status"].isin([0, 3])]
    coords: dict[str, Any] = {}
    for k in an.keys:
        labels = list(pd.unique(have[k].dropna())) if k in have else []
        if k == "period":
            labels = _period_order([str(x) for x in labels])
        coords[k] = labels
    codes = []
    for k in an.keys:
        col = have[k] if k in have else pd.Series([], dtype=object)  # no point computed: empty axes
        codes.append(
            pd.Categorical(col.astype(str) if k == "period" else col, categories=coords[k]).codes
        )
    iy = have["iy"].to_numpy(dtype=np.int64)
    ix = have["ix"].to_numpy(dtype=np.int64)
    dims = (*an.keys, "latitude", "longitude")
    shape = (*(len(coords[k]) for k in an.keys), ny, nx)
    values = [
        c
        for c in numeric_columns(have, an.keys)
        if c not in ("iy", "ix", "status") and c not in BASIS
    ]
    ds = xr.Dataset(
        coords={k: (k, np.asarray(v)) for k, v in coords.items()}
        | {"latitude": ("latitude", source.latitude), "longitude": ("longitude", source.longitude)}
    )
    idx = (*codes, iy, ix)
    for v in values:
        arr = np.full(shape, np.nan)
        arr[idx] = have[v].to_numpy(dtype=np.float64)
        ds[v] = (dims, arr, {"long_name": v.replace("_", " "), "units": _units(v)})
    status = np.full((ny, nx), 1, dtype=np.int8)
    heads = long.drop_duplicates(["iy", "ix"])
    status[heads["iy"].to_numpy(), heads["ix"].to_numpy()] = heads["status"].to_numpy(dtype=np.int8)
    ds["point_status"] = (
        ("latitude", "longitude"),
        status,
        {
            "long_name": "per-point result flag",
            "flag_values": np.array(list(STATUS), dtype=np.int8),
            "flag_meanings": " ".join(STATUS.values()),
            "comment": f"no_data: land or every value missing; no_result: the site kernel refused the "
            f"series (see the points table's message); short_record: computed from fewer than "
            f"{SHORT_YEARS:g} years of usable data (RP-H103 8.3.4)",
        },
    )
    first = have.drop_duplicates(["iy", "ix"])
    for b in BASIS:
        if b in first:
            arr = np.full((ny, nx), np.nan)
            arr[first["iy"].to_numpy(), first["ix"].to_numpy()] = first[b].to_numpy(
                dtype=np.float64
            )
            ds[b] = (
                ("latitude", "longitude"),
                arr,
                {
                    "long_name": b.replace("_", " "),
                    "units": "%" if b.endswith("pct") else _units(b),
                },
            )
    ds["latitude"].attrs = {"standard_name": "latitude", "units": "degrees_north"}
    ds["longitude"].attrs = {"standard_name": "longitude", "units": "degrees_east"}
    if "duration_h" in ds.coords:
        ds["duration_h"].attrs = {"long_name": "window length", "units": "h"}
    ds["period"].attrs = {"long_name": "calendar period (Jan..Dec, seasons, years, all)"}
    ds.attrs = {
        "Conventions": "CF-1.8",
        "title": f"wxops grid {analysis}: {an.long_name}",
        "source": f"wxops grid {analysis} on grid {source.name!r}",
        "grid": source.name,
        "analysis": analysis,
        "parameters": json.dumps(params, default=_jsonable),
        "time_coverage_start": source.times[0].strftime("%Y-%m-%dT%H:%M:%SZ"),
        "time_coverage_end": source.times[-1].strftime("%Y-%m-%dT%H:%M:%SZ"),
        "time_step_hours": source.step / pd.Timedelta(hours=1),
        "references": "DNV-RP-H103 (2010) Section 8; wxops docs/methods.md 12",
    }
    points = long.assign(
        latitude=source.latitude[long["iy"].to_numpy()],
        longitude=source.longitude[long["ix"].to_numpy()],
    )
    points["status"] = points["status"].map(STATUS)
    lead = ["latitude", "longitude", "iy", "ix", "status", "message"]
    points = points[lead + [c for c in points.columns if c not in lead]]
    return ds, points


#: glibc's mmap threshold in the workers [bytes]. distributed starts its workers with
#: ``MALLOC_TRIM_THRESHOLD_`` set (to hand freed memory back to the system), which also freezes
#: glibc's adaptive mmap threshold at 128 kB: every array of a point's series (87,672 hourly
#: float64 values are 700 kB) is then mmapped, page-faulted in and unmapped again, and the kernels
#: ran 2.2x slower in a worker than in a plain process (42 against 19 ms per point, 10 years
#: hourly). Arrays under 64 MB come from the heap instead; the trim threshold still returns the
#: heap's free top to the system.
MMAP_THRESHOLD_BYTES = 64 * 2**20


def worker_environ() -> dict[str, Any]:
    """Environment of the local cluster's worker processes: dask's defaults plus the mmap threshold.

    For a cluster of your own (``--scheduler``), give the workers the same variable
    (``MALLOC_MMAP_THRESHOLD_=67108864``) or the same dask config key,
    ``distributed.nanny.pre-spawn-environ``.
    """
    import dask
    import distributed  # noqa: F401  (loads distributed's defaults into dask.config)

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    env.setdefault("MALLOC_MMAP_THRESHOLD_", MMAP_THRESHOLD_BYTES)
    return env


@contextlib.contextmanager
def _environ_restored(keys: Any) -> Iterator[None]:
    """Give ``os.environ``'s ``keys`` back their values afterwards.

    A local cluster's nannies apply ``pre-spawn-environ`` to this process's own environment
    before they start the workers, and leave it there: every later subprocess would inherit
    the workers' allocator settings.
    """
    before = {k: os.environ.get(k) for k in keys}
    try:
        yield
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def make_client(
    workers: int | None = None,
    scheduler: str | None = None,
    *,
    memory_limit: str | None = None,
    processes: bool = True,
) -> Iterator[Any]:
    """A :class:`distributed.Client`: to ``scheduler`` when given, else a LocalCluster sized to the machine.

    The local cluster has one single-threaded worker per core (the kernels
    are numpy, one point at a time), or ``workers``; memory per worker is the
    machine's memory divided among them unless ``memory_limit`` says otherwise.
    """
    import logging

    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise GridRunError(f"cannot reach the dask scheduler at {scheduler}: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise InputError(f"--workers {n}: at least 1")
    # A successful run prints nothing of dask's: its workers log a heartbeat traceback when the
    # cluster shuts down, and any real failure reaches the user as GridRunError from the
    # futures. CRITICAL keeps only what would abort the process.
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    env = worker_environ()
    with (
        _environ_restored(env),
        dask.config.set({"distributed.nanny.pre-spawn-environ": env}),
        LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=processes,
            dashboard_address=":0",
            memory_limit=memory_limit or "auto",
            silence_logs=logging.CRITICAL,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client
