"""Render the report's figures in background processes while the next sections are built.

Figures are the slow part of a report (matplotlib's layout and SVG/Agg drawing, a few
tenths of a second each); the sections' analyses are the other part. A
:class:`FigureRenderer` forks one worker per built section (POSIX ``fork``: the
worker inherits the figures, nothing is pickled), which draws that section's figures
(an RGBA raster for the PDF, its PNG for the HTML, or SVG text) into files of a
temporary folder and sends their names back; the parent meanwhile builds the next
section. :meth:`FigureRenderer.collect` stores the
results on each :class:`FigureItem` (``item.rendered``), where the writers take them.

On other systems than Linux (no safe ``fork``) or with ``WXOPS_REPORT_WORKERS=0`` the
figures are drawn on demand in the calling process: same output, serial.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import shutil
import sys
import tempfile
import warnings
import weakref
from multiprocessing.connection import Connection
from typing import Any

from wxops.reports.model import FigureItem
from wxops.reports.style import fit_titles, png_from_rgba, rgba_array, svg_text

__all__ = ["FIG_DPI", "FORMATS", "FigureRenderer", "formats_for", "render_item"]

FIG_DPI = 150  # raster of a figure on the PDF page (full text width ~ 6.9 in)


#: what each writer asks of a figure: the HTML an inline SVG (vector) or a PNG of the raster the
#: PDF uses (one drawing serves both: the default, and half the CPU), the PDF the raster
FORMATS: dict[str, dict[str, str]] = {
    "html": {"svg": "svg", "png": "png"},
    "pdf": {"svg": "rgba", "png": "rgba"},
}


def formats_for(render: tuple[str, ...], html_figures: str = "png") -> tuple[str, ...]:
    """The drawings ``render`` (``"html"``, ``"pdf"``) needs, with HTML figures as ``html_figures``."""
    return tuple(dict.fromkeys(FORMATS[r][html_figures] for r in render))


def render_item(item: FigureItem, formats: tuple[str, ...]) -> dict[str, Any]:
    """Draw one figure in the requested formats (``"svg"``, ``"rgba"``, ``"png"``).

    The raster is drawn first: its draw also computes the figure's constrained layout
    (about half the cost of a figure), which the SVG then reuses; the PNG is the same
    raster, encoded.
    """
    out: dict[str, Any] = {}
    if not item.rendered:
        fit_titles(item.figure)  # long titles wrap, not cut at the figure's edge
    if "rgba" in formats or "png" in formats:
        rgba = item.rendered.get("rgba")
        if rgba is None:
            rgba = rgba_array(item.figure, dpi=FIG_DPI)
        if "rgba" in formats:
            out["rgba"] = rgba
        if "png" in formats:
            out["png"] = png_from_rgba(rgba, dpi=FIG_DPI)
    if "svg" in formats:
        out["svg"] = svg_text(item.figure)
    return out


def _save(folder: str, name: str, drawings: dict[str, Any]) -> dict[str, str]:
    """Write one figure's drawings into ``folder``; returns format -> file."""
    import numpy as np

    files = {}
    for fmt, value in drawings.items():
        path = os.path.join(folder, f"{name}.{fmt}")
        if fmt == "rgba":
            np.save(path, value, allow_pickle=False)
            path += ".npy"
        else:
            with open(path, "wb") as fh:
                fh.write(value.encode("utf-8") if isinstance(value, str) else value)
        files[fmt] = path
    return files


def _load(files: dict[str, str]) -> dict[str, Any]:
    """The drawings :func:`_save` wrote (and the files removed)."""
    import numpy as np

    out: dict[str, Any] = {}
    for fmt, path in files.items():
        if fmt == "rgba":
            out[fmt] = np.load(path, allow_pickle=False)
        else:
            with open(path, "rb") as fh:
                data = fh.read()
            out[fmt] = data.decode("utf-8") if fmt == "svg" else data
        os.unlink(path)
    return out


def _worker(
    items: list[FigureItem], formats: tuple[str, ...], conn: Connection, folder: str, tag: str
) -> None:
    # The drawings go through files and only their names through the pipe: a pipe holds 64 kB,
    # and a worker sending a 2.8 MB raster would wait for the parent to read it, which it
    # does only once every section is built (the workers would stall after one figure each).
    try:
        for k, item in enumerate(items):
            conn.send((k, _save(folder, f"{tag}-{k}", render_item(item, formats))))
    finally:
        conn.send(None)
        conn.close()


def _workers() -> int:
    env = os.environ.get("WXOPS_REPORT_WORKERS")
    if env is not None:
        try:
            return max(0, int(env))
        except ValueError:
            return 0
    return os.cpu_count() or 1


class FigureRenderer:
    """Forked workers drawing figures in the background (see the module docstring).

    Parameters
    ----------
    formats : which drawings to make: ``"png"`` or ``"svg"`` (HTML), ``"rgba"`` (PDF).
    """

    def __init__(self, formats: tuple[str, ...]) -> None:
        self.formats = tuple(f for f in formats if f in ("svg", "rgba", "png"))
        self.max_workers = _workers()
        # fork only on Linux: macOS lists it but forking a process that has used system
        # frameworks is unsafe there
        self.enabled = (
            bool(self.formats)
            and self.max_workers > 0
            and sys.platform.startswith("linux")
            and "fork" in mp.get_all_start_methods()
        )
        self._ctx = mp.get_context("fork") if self.enabled else None
        self._jobs: list[tuple[Any, Any, list[FigureItem]]] = []
        self._queue: list[list[FigureItem]] = []  # sections waiting for a free core
        self._started = 0
        self._folder: str | None = None  # the workers' drawings, until collected
        self._cleanup: Any = None

    def submit(self, items: list[FigureItem]) -> None:
        """Queue ``items`` for a worker of their own, started when a core is free.

        While the sections are being built, the workers leave one core to the report
        process (on 2 cores: one worker at a time, the others queued): six workers at once
        would take two thirds of the CPU from the builds they overlap.
        """
        items = [i for i in items if not all(f in i.rendered for f in self.formats)]
        if not self.enabled or not items:
            return
        for i in items:
            i.renderer = self
        self._queue.append(items)
        self._start_ready(max(1, self.max_workers - 1))

    def wait_for(self, item: FigureItem) -> None:
        """Collect workers, oldest first, until ``item``'s drawings are in (a writer's call)."""
        while item.renderer is self and (self._queue or self._jobs):
            self._start_ready(self.max_workers)
            self._drain(self._jobs[0])
        item.renderer = None

    def _start_ready(self, limit: int) -> None:
        """Start queued workers while fewer than ``limit`` are running."""
        while self._queue and sum(p.is_alive() for p, _, _ in self._jobs) < limit:
            self._start(self._queue.pop(0))

    def _start(self, items: list[FigureItem]) -> None:
        if self._folder is None:
            self._folder = tempfile.mkdtemp(prefix="wxops-figures-")
            self._cleanup = weakref.finalize(self, shutil.rmtree, self._folder, True)
        ctx = self._ctx
        assert ctx is not None, "submit queues work only when forking is enabled"
        recv, send = ctx.Pipe(duplex=False)
        self._started += 1
        proc = ctx.Process(
            target=_worker,
            args=(items, self.formats, send, self._folder, f"s{self._started}"),
            daemon=True,
        )
        with warnings.catch_warnings():
            # Python >= 3.12 warns on fork() with threads (DuckDB's): the worker only draws
            # matplotlib figures, it touches no lock those threads hold
            warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*fork.*")
            proc.start()
        send.close()
        self._jobs.append((proc, recv, items))

    def _drain(self, job: tuple[Any, Any, list[FigureItem]]) -> None:
        proc, recv, items = job
        try:
            while True:
                msg = recv.recv()
                if msg is None:
                    break
                k, files = msg
                items[k].rendered.update(_load(files))
        except EOFError:
            pass  # the worker died: the figures left are drawn on demand
        proc.join()
        recv.close()
        self._jobs.remove(job)
        for i in items:  # delivered; from a worker that died, the rest is drawn on demand
            i.renderer = None

    def abort(self) -> None:
        """Stop every worker (the build failed: nobody will read their drawings)."""
        for proc, recv, _ in self._jobs:
            proc.terminate()
            proc.join()
            recv.close()
        for items in [j[2] for j in self._jobs] + self._queue:
            for i in items:
                i.renderer = None
        self._jobs.clear()
        self._queue.clear()
        self._remove_folder()

    def _remove_folder(self) -> None:
        if self._cleanup is not None:
            self._cleanup()  # removes the drawings' folder (once)
        self._folder, self._cleanup = None, None

    def collect(self) -> None:
        """Wait for every worker and store its drawings on the figure items."""
        while self._queue or self._jobs:
            self._start_ready(self.max_workers)  # nothing else to do now: every core draws
            self._drain(self._jobs[0])
        self._remove_folder()
