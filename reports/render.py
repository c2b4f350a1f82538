"""Render the report's figures in background processes while the next sections are built.

Figures are the slow part of a report (matplotlib's layout and SVG/Agg drawing, a few
tenths of a second each); the sections' analyses are the other part. A
:class:`FigureRenderer` forks one worker per built section (POSIX ``fork``: the
worker inherits the figures, nothing is pickled but the results), which draws that
section's figures as SVG text (HTML) and/or an RGBA raster (PDF) and sends them back;
the parent meanwhile builds the next section. :meth:`FigureRenderer.collect` stores the
results on each :class:`FigureItem` (``item.rendered``), where the writers take them.

On other systems than Linux (no safe ``fork``) or with ``WXOPS_REPORT_WORKERS=0`` the
figures are drawn on demand in the calling process: same output, serial.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
import warnings
from typing import Any

from wxops.reports.model import FigureItem
from wxops.reports.style import png_from_rgba, rgba_array, svg_text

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


def _worker(items: list[FigureItem], formats: tuple[str, ...], conn) -> None:
    try:
        for k, item in enumerate(items):
            conn.send((k, render_item(item, formats)))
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
    formats : which drawings to make: ``"svg"`` (HTML), ``"rgba"`` (PDF).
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

    def submit(self, items: list[FigureItem]) -> None:
        """Start drawing ``items`` in a new worker (at most ``max_workers`` running)."""
        items = [i for i in items if not all(f in i.rendered for f in self.formats)]
        if not self.enabled or not items:
            return
        # no waiting here: the parent goes on building; the OS shares the cores between the
        # workers (one per section, a handful), and collect() gathers them at the end
        recv, send = self._ctx.Pipe(duplex=False)
        proc = self._ctx.Process(target=_worker, args=(items, self.formats, send), daemon=True)
        with warnings.catch_warnings():
            # Python >= 3.12 warns on fork() with threads (DuckDB's): the worker only draws
            # matplotlib figures, it touches no lock those threads hold
            warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*fork.*")
            proc.start()
        send.close()
        self._jobs.append((proc, recv, items))

    def _drain(self, job) -> None:
        proc, recv, items = job
        try:
            while True:
                msg = recv.recv()
                if msg is None:
                    break
                k, res = msg
                items[k].rendered.update(res)
        except EOFError:
            pass  # the worker died: the figures left are drawn on demand
        proc.join()
        recv.close()
        self._jobs.remove(job)

    def abort(self) -> None:
        """Stop every worker (the build failed: nobody will read their drawings)."""
        for proc, recv, _ in self._jobs:
            proc.terminate()
            proc.join()
            recv.close()
        self._jobs.clear()

    def collect(self) -> None:
        """Wait for every worker and store its drawings on the figure items."""
        for job in list(self._jobs):
            self._drain(job)
