"""One print-friendly, deterministic matplotlib style for every report figure.

Figures are built as bare :class:`matplotlib.figure.Figure` objects (no
``pyplot``, so no global figure registry and nothing to leak between reports)
inside :func:`styled`, which applies :data:`RC`. Output is deterministic: a
fixed font bundled with matplotlib (DejaVu Sans), a fixed ``svg.hashsalt``,
text drawn as paths, no dates in the metadata, so the same data give the same
bytes (tests compare them).
"""

from __future__ import annotations

import base64
import io
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any, Literal

import matplotlib
from matplotlib.figure import Figure  # bare Figures need no GUI backend, and set none
from matplotlib.rcsetup import cycler  # matplotlib.cycler is this one; its stub omits it
from matplotlib.typing import RcKeyType

if TYPE_CHECKING:  # numpy is imported where an array is made
    import numpy as np

__all__ = [
    "FIG_H_IN",
    "FIG_W_IN",
    "PALETTE",
    "RC",
    "add_caption",
    "new_figure",
    "pdf_metadata",
    "png_base64",
    "png_bytes",
    "png_from_rgba",
    "rgba_array",
    "styled",
    "svg_text",
]

#: default figure size for one plot on an A4 page [in]
FIG_W_IN, FIG_H_IN = 7.5, 4.2

#: colour cycle that stays distinct in greyscale print (Okabe-Ito, colour-blind safe)
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442")

RC: dict[RcKeyType, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "grid.color": "#cccccc",
    "grid.linewidth": 0.5,
    "axes.edgecolor": "#333333",
    "axes.linewidth": 0.8,
    "axes.prop_cycle": cycler(color=list(PALETTE)),
    "lines.linewidth": 1.4,
    "figure.facecolor": "white",
    "axes.facecolor": "white",
    "savefig.facecolor": "white",
    "figure.dpi": 100,
    "savefig.dpi": 110,
    "svg.hashsalt": "wxops-report",
    "svg.fonttype": "path",
    "pdf.fonttype": 42,
    "path.simplify": True,
    "image.cmap": "viridis",
}


@contextmanager
def styled() -> Iterator[None]:
    """Apply the report style (:data:`RC`) for building and saving figures."""
    with matplotlib.rc_context(RC):
        yield


def new_figure(
    nrows: int = 1,
    ncols: int = 1,
    *,
    width_in: float = FIG_W_IN,
    height_in: float = FIG_H_IN,
    layout: Literal["constrained", "compressed", "tight"] | None = "constrained",
    **subplot_kw: Any,
) -> tuple[Figure, Any]:
    """A bare Figure and its axes (``Figure.subplots``), in the report style.

    Call inside :func:`styled` so that the rc parameters apply to the artists.
    """
    fig = Figure(figsize=(width_in, height_in), layout=layout)
    axes = fig.subplots(nrows, ncols, squeeze=True, **subplot_kw)
    return fig, axes


def add_caption(fig: Figure, caption: str) -> None:
    """Write ``caption`` (site and data span) under the plot, small and grey."""
    if caption:
        fig.supxlabel(caption, fontsize=7.0, color="#555555", x=0.99, ha="right")


def fit_titles(fig: Figure) -> None:
    """Wrap every figure and axes title that is wider than the room it has onto more lines.

    Titles name the network, the start and the record ("Foundation campaign (60 monopiles):
    probabilistic schedule (start 07-15, 21 record years)"): on one line they run past the
    figure's edge and are cut. The width is measured with the Agg renderer (text layout
    only, nothing drawn); the room of an axes title is 72 % of its grid columns' share of
    the figure's width (the axes' final place is known only once the constrained layout
    has run), of a suptitle the figure's width. Idempotent.
    """
    import textwrap

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = None
    fig_w = fig.get_figwidth() * fig.dpi
    texts = []
    for ax in fig.axes:
        spec = ax.get_subplotspec()
        share = 1.0
        if spec is not None:
            ncols = spec.get_gridspec().ncols
            share = (spec.colspan.stop - spec.colspan.start) / ncols
        # the centre title and matplotlib's left and right ones (loc="left"/"right")
        for t in (ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None)):
            if t is None:
                continue
            # centred over its axes, which leave room for tick labels on the left: a title
            # within 72 % of the columns' width stays on the figure
            texts.append((t, 0.72 * share * fig_w))
    sup = getattr(fig, "_suptitle", None)
    if sup is not None:
        texts.append((sup, 0.96 * fig_w))
    for t, room in texts:
        text = t.get_text()
        if not text or "\n" in text:
            continue
        if renderer is None:
            canvas = fig.canvas if hasattr(fig.canvas, "get_renderer") else FigureCanvasAgg(fig)
            renderer = canvas.get_renderer()
        width = t.get_window_extent(renderer).width
        if width > room:
            chars = max(12, int(len(text) * room / width))
            t.set_text("\n".join(textwrap.wrap(text, chars)))


def _freeze_layout(fig: Figure) -> None:
    # The constrained layout is computed on the first save; later saves (HTML then PDF)
    # reuse those positions instead of paying for the layout again.
    if fig.get_layout_engine() is not None:
        fig.set_layout_engine("none")


def svg_text(fig: Figure) -> str:
    """The figure as SVG text without the XML prolog (for inline HTML); deterministic."""
    buf = io.StringIO()
    with styled():
        # no RDF metadata block (it only adds creativecommons/purl URIs and a date to every figure)
        fig.savefig(
            buf,
            format="svg",
            metadata={"Date": None, "Creator": None, "Format": None, "Type": None},
        )
    _freeze_layout(fig)
    text = buf.getvalue()
    start = text.find("<svg")
    return text[start:] if start >= 0 else text


def png_bytes(fig: Figure, *, dpi: float = 110) -> bytes:
    """The figure as PNG bytes (no Software/time chunks: deterministic)."""
    buf = io.BytesIO()
    with styled():
        fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    _freeze_layout(fig)
    return buf.getvalue()


def rgba_array(fig: Figure, *, dpi: float = 110) -> np.ndarray:
    """The figure rendered by Agg as an ``(h, w, 4)`` uint8 array (no PNG encoding)."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    with styled():
        old = fig.dpi
        fig.set_dpi(dpi)
        try:
            canvas = FigureCanvasAgg(fig)
            canvas.draw()
            arr = np.asarray(canvas.buffer_rgba()).copy()
        finally:
            fig.set_dpi(old)
    _freeze_layout(fig)
    return arr


def png_from_rgba(rgba: Any, *, dpi: float = 110) -> bytes:
    """An Agg raster (``(h, w, 4)`` uint8, opaque white background) as PNG bytes.

    Stored as RGB (the report's figures are opaque), with the resolution in the
    file and no other metadata: deterministic, and a quarter smaller than RGBA.
    """
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(rgba[..., :3]).save(buf, format="png", dpi=(dpi, dpi))
    return buf.getvalue()


def png_base64(fig: Figure, *, dpi: float = 110) -> str:
    """The figure as a base64 PNG string (for ``data:image/png;base64,...``)."""
    return base64.b64encode(png_bytes(fig, dpi=dpi)).decode("ascii")


def pdf_metadata(title: str) -> dict[str, Any]:
    """PDF document metadata with no creation date (deterministic PDFs)."""
    return {
        "Title": title,
        "Creator": "wxops",
        "Producer": "wxops (matplotlib)",
        "CreationDate": None,
        "ModDate": None,
    }
