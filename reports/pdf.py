"""PDF from the same content as the HTML: matplotlib's PDF backend, A4 portrait pages.

Why this and not an HTML-to-PDF renderer: it needs nothing beyond matplotlib
(no pango/cairo system libraries, no browser), so a PDF can be made wherever
the HTML can, and the output is deterministic (no dates in the metadata,
text in the standard Helvetica every PDF reader has, figures as rasters in DejaVu Sans).

Layout: a title page with the contents (page numbers) and the summary; every other
section starts a new page and
flows its heading, warnings, error, text, tables (drawn as text on the page,
headers wrapped, split across pages with the header repeated, and split by
columns when too wide) and figures (rasterised at 150 dpi, aspect kept, two to
a page where they fit: :func:`figure_size_pt`) top to bottom. Every page carries
"page i of n" in its footer.
:func:`page_plan` computes the pages before anything is drawn, so the page
count is known (tests compare it with the pages pdftoppm renders).
"""

from __future__ import annotations

import io
import logging
import textwrap
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from wxops.reports.cells import frame_rows
from wxops.reports.model import Report, Section, Table
from wxops.reports.style import pdf_metadata, styled

__all__ = ["PAGE_H_IN", "PAGE_W_IN", "page_plan", "render_pdf"]

PAGE_W_IN, PAGE_H_IN = 8.27, 11.69  # A4 portrait
_MARGIN_PT = 50.0
_W_PT = PAGE_W_IN * 72 - 2 * _MARGIN_PT
_H_PT = PAGE_H_IN * 72 - 2 * _MARGIN_PT - 14  # room for the footer
_TEXT_PT, _LINE_PT = 8.5, 11.5
#: The PDF's text is set in the standard Helvetica of every PDF reader (matplotlib's
#: ``pdf.use14corefonts``): no font is embedded and text is laid out from the font's AFM
#: metrics, 2.6x faster than laying out and subsetting DejaVu Sans (5.0 s against 1.9 s for
#: the 27 pages of 40 years of data). The figures are rasters, so they keep DejaVu Sans.
PDF_RC: Any = {"pdf.use14corefonts": True, "font.family": "Helvetica"}
_TAB_PT = 6.8
_PART_PT = 8.0  # height of the "columns i/n" line above a column chunk of a wide table [pt]
_CHAR_W = 0.56  # average glyph width [em] (DejaVu Sans; Helvetica's is a little less: wraps early)
_WRAP = int(_W_PT / (_TEXT_PT * _CHAR_W))
_MAX_CELL = 60  # characters of a text cell on paper


@dataclass
class Block:
    kind: str  # h1 | h2 | h3 | p | meta | warn | error | table | figure
    height: float
    data: Any = None


@dataclass
class Page:
    blocks: list[Block] = field(default_factory=list)
    used: float = 0.0


def _lines(text: str, width: int = _WRAP) -> list[str]:
    out: list[str] = []
    for para in str(text).split("\n"):
        out += textwrap.wrap(para, width) or [""]
    return out


def _text_blocks(kind: str, text: str, size_pt: float = _TEXT_PT) -> list[Block]:
    width = int(_W_PT / (size_pt * _CHAR_W))
    return [Block(kind, _LINE_PT * size_pt / _TEXT_PT, line) for line in _lines(text, width)]


def wrap_header(text: str, width: int, max_lines: int = 3) -> list[str]:
    """A column header broken into lines of about ``width`` characters.

    Breaks after spaces and underscores (``tau_c_h`` -> ``tau_c_`` / ``h``), never inside
    a word or a bracketed unit; at most ``max_lines`` lines (the last one takes the rest).
    """
    import re

    tokens = re.findall(r"\[[^\]]*\]\s*|[^\s_]+[\s_]*|[\s_]+", text)
    lines: list[str] = []
    cur = ""
    for tok in tokens:
        if cur and len(cur) + len(tok.rstrip()) > width and len(lines) < max_lines - 1:
            lines.append(cur.rstrip())
            cur = ""
        cur += tok
    lines.append(cur.rstrip())
    return [ln for ln in lines if ln] or [""]


def _col_widths(header: list[str], body: list[list[str]]) -> tuple[list[float], list[list[str]]]:
    """Column widths [pt] and the wrapped headers: a header longer than its column's values
    wraps (after ``_`` or a space) rather than widening the column or running into the next."""
    widths, heads = [], []
    for j, h in enumerate(header):
        body_chars = max((len(r[j]) for r in body), default=0)
        lines = wrap_header(h, max(body_chars, 7), 4) if len(h) > max(body_chars, 7) else [h]
        # headers are bold (wider glyphs)
        chars = max(body_chars, 1.12 * max(len(x) for x in lines))
        widths.append(chars * _TAB_PT * _CHAR_W + 6)
        heads.append(lines)
    return widths, heads


def _table_blocks(t: Table) -> list[Block]:
    """Title, then chunks of rows (header repeated) and of columns (index repeated)."""
    show_index = t.show_index()
    frame = t.display_frame()
    header, body = frame_rows(frame, t.floatfmt, show_index, t.formats, t.zero_blank)
    # long text cells are shortened on paper (the HTML and the workbook keep them whole)
    body = [[c if len(c) <= _MAX_CELL else c[: _MAX_CELL - 1] + "\u2026" for c in r] for r in body]
    shade = (
        t.shade.reindex_like(frame).fillna(False).to_numpy(dtype=bool)
        if t.shade is not None
        else None
    )
    widths, heads = _col_widths(header, body)
    n_hdr = max((len(h) for h in heads), default=1)
    n_idx = 1 if show_index else 0
    left = [True] * n_idx + [frame[c].dtype.kind not in "ifub" for c in frame.columns]
    # the key column (index, else a leading text column) repeats in every column chunk
    lead = 1 if (show_index or (len(left) > 1 and left[0])) else 0
    # Column chunks that fit the text width (the index column repeats in each).
    chunks: list[list[int]] = []
    cur: list[int] = []
    w = sum(widths[:lead])
    for j in range(lead, len(header)):
        if cur and w + widths[j] > _W_PT:
            chunks.append(cur)
            cur, w = [], sum(widths[:lead])
        cur.append(j)
        w += widths[j]
    chunks.append(cur)
    blocks = [Block("h3", 16.0, t.title)]
    rows_per = max(1, int((_H_PT - 40) // _ROW_PT) - 1)
    for ci, cols in enumerate(chunks):
        sel = list(range(lead)) + cols
        for r0 in range(0, max(len(body), 1), rows_per):
            rows = body[r0 : r0 + rows_per]
            sh = None
            if shade is not None:
                sh = [
                    [j >= n_idx and bool(shade[r0 + i, j - n_idx]) for j in sel]
                    for i in range(len(rows))
                ]
            data = {
                "header": [heads[j] for j in sel],
                "rows": [[r[j] for j in sel] for r in rows],
                "widths": [widths[j] for j in sel],
                "shade": sh,
                "left": [left[j] for j in sel],
                "part": (f"columns {ci + 1}/{len(chunks)}" if len(chunks) > 1 else ""),
            }
            # a column chunk's "columns i/n" label gets its own line above the table
            blocks.append(
                Block(
                    "table",
                    _ROW_PT * (len(rows) + n_hdr) + 4 + (_PART_PT if data["part"] else 0),
                    data,
                )
            )
    if t.note:
        blocks += _text_blocks("note", t.note, 7.5)
    blocks.append(Block("gap", 8.0))
    return blocks


_FIG_CAP_PT = 18.0  # caption line under a figure [pt]
_CAP_LINE_PT = 9.0  # each further caption line [pt]
_CAP_SIZE_PT = 7.5
_HALF_PT = (_H_PT - 26.0) / 2 - _FIG_CAP_PT  # a figure this high pairs with another on a page


def figure_size_pt(h_px: int, w_px: int) -> tuple[float, float]:
    """(width, height) [pt] of a figure on the page, its aspect kept.

    Full text width, unless that makes it a little too high to share a page with another
    figure (up to 25 % over half the page: it is shrunk to half a page) or higher than the
    page (shrunk to fit); tall figures (Gantt charts, small multiples) keep their size.
    """
    w, h = _W_PT, _W_PT * h_px / w_px
    limit = _HALF_PT if h <= 1.25 * _HALF_PT else _H_PT - 40.0
    if h > limit:
        w, h = w * limit / h, limit
    return w, h


def _figure_block(item) -> Block:
    img = item.rgba()
    w, h = figure_size_pt(*img.shape[:2])
    cap = item.title + (f" \u2014 {item.note}" if item.note else "")
    # the whole caption, wrapped (up to 3 lines), not shortened
    lines = _lines(cap, int(_W_PT / (_CAP_SIZE_PT * _CHAR_W)))[:3]
    extra = _CAP_LINE_PT * (len(lines) - 1)
    return Block(
        "figure",
        h + _FIG_CAP_PT + extra,
        {"img": img, "h": h, "w": w, "caption": lines, "extra": extra},
    )


def _section_blocks(s: Section, number: int) -> list[Block]:
    blocks = [Block("h2", 26.0, f"{number}. {s.title}")]
    for w in s.warnings:
        blocks += _text_blocks("warn", "Warning: " + w)
    if s.error:
        blocks += _text_blocks("error", "This section failed: " + s.error)
    for t in s.text:
        blocks += _text_blocks("p", t) + [Block("gap", 4.0)]
    for tab in s.tables:
        if not tab.export_only:
            blocks += _table_blocks(tab)
    blocks += [_figure_block(f) for f in s.figures]
    return blocks


_MIN_SPLIT_ROWS = 4  # a table split at a page end leaves at least this many rows on each side


def _split_table(b: Block, room: float) -> tuple[Block, Block] | None:
    """A table chunk cut into the rows that fit ``room`` [pt] and the rest (header repeated on
    both), or None when fewer than :data:`_MIN_SPLIT_ROWS` rows would be on either side."""
    d = b.data
    fixed = b.height - _ROW_PT * len(d["rows"])  # header lines, "columns i/n" line, margin
    k = int((room - fixed) // _ROW_PT)
    if k < _MIN_SPLIT_ROWS or len(d["rows"]) - k < _MIN_SPLIT_ROWS:
        return None
    head = dict(d, rows=d["rows"][:k], shade=d["shade"][:k] if d["shade"] else d["shade"])
    tail = dict(d, rows=d["rows"][k:], shade=d["shade"][k:] if d["shade"] else d["shade"])
    return (
        Block("table", fixed + _ROW_PT * k, head),
        Block("table", fixed + _ROW_PT * (len(d["rows"]) - k), tail),
    )


_MIN_FIG_SCALE = 0.75  # a figure is shrunk to this share of its height at most to fit a page


def _shrink_figure(b: Block, room: float) -> Block | None:
    """The figure made smaller (aspect kept) to fit ``room`` [pt], or None when it would lose
    more than a quarter of its height (it then starts the next page)."""
    d = b.data
    scale = (room - _FIG_CAP_PT - d["extra"]) / d["h"]
    if scale < _MIN_FIG_SCALE:
        return None
    return Block(
        "figure",
        d["h"] * scale + _FIG_CAP_PT + d["extra"],
        dict(d, h=d["h"] * scale, w=d["w"] * scale),
    )


def _paginate(blocks: list[Block]) -> list[Page]:
    """Blocks flowed onto pages: a heading stays with what follows it, a table that does not
    fit the rest of a page fills it and goes on (header repeated) on the next, a figure that
    does not fit is shrunk a little to fit (at most by a quarter), else starts the next page;
    then pages left less than half full take figures from the page before (:func:`_balance`)."""
    pages = [Page()]
    queue = list(blocks)
    while queue:
        b = queue.pop(0)
        need = b.height
        if b.kind in ("h2", "h3") and queue:
            nxt = queue[0]
            # keep a heading with what follows it (with the first rows of a table)
            need += (
                nxt.height
                if nxt.kind != "table"
                else min(nxt.height, nxt.height - _ROW_PT * (len(nxt.data["rows"]) - 4))
            )
        if pages[-1].used + need > _H_PT and pages[-1].blocks:
            room = _H_PT - pages[-1].used
            parts = _split_table(b, room) if b.kind == "table" else None
            small = _shrink_figure(b, room) if b.kind == "figure" else None
            if parts is not None:
                b, rest = parts
                queue.insert(0, rest)
            elif small is not None:
                b = small
            else:
                pages.append(Page())
        pages[-1].blocks.append(b)
        pages[-1].used += b.height
    _balance(pages)
    return pages


def _balance(pages: list[Page]) -> None:
    """Fill a page left less than half full (the next figure needs a page of its own) with
    the last figures of the page before, while that one stays at least half full: the order
    is kept. The last page (the end of the chapter) may stay short."""
    half = 0.5 * _H_PT
    for i in range(1, len(pages) - 1):
        prev, page = pages[i - 1], pages[i]
        while page.used < half and prev.blocks and prev.blocks[-1].kind == "figure":
            b = prev.blocks[-1]
            if prev.used - b.height < half or page.used + b.height > _H_PT:
                break
            prev.blocks.pop()
            prev.used -= b.height
            page.blocks.insert(0, b)
            page.used += b.height


def _title_blocks(report: Report, page_of: list[int] | None) -> list[Block]:
    title = _text_blocks("h1", report.title, 16.0) + [Block("gap", 8.0)]
    title += _text_blocks("meta", report.caption)
    for k, v in report.meta.items():
        title += _text_blocks("meta", f"{k}: {v}")
    title.append(Block("gap", 12.0))
    title.append(Block("h3", 16.0, "Contents"))
    for i, s in enumerate(report.sections):
        page = f"page {page_of[i]}" if page_of else "page 000"
        title.append(
            Block("toc", _LINE_PT, (f"{i + 1}. {s.title}" + (" (failed)" if s.error else ""), page))
        )
    title.append(Block("gap", 14.0))
    return title


def page_plan(report: Report) -> list[Page]:
    """The pages of the PDF, computed before drawing.

    Page 1: title, contents (with page numbers) and the first section when it is the
    summary; every other section starts a new page.
    """

    def plan(page_of: list[int] | None) -> tuple[list[Page], list[int]]:
        blocks = _title_blocks(report, page_of)
        secs = list(enumerate(report.sections))
        starts: list[int] = []
        if secs and secs[0][1].key == "summary":
            starts.append(1)
            blocks += _section_blocks(secs[0][1], 1)
            secs = secs[1:]
        pages = _paginate(blocks)
        if starts:
            # the summary's heading may have moved to page 2 when the contents are long
            starts[0] = next(
                n for n, p in enumerate(pages, 1) if any(b.kind == "h2" for b in p.blocks)
            )
        for i, s in secs:
            starts.append(len(pages) + 1)
            pages += _paginate(_section_blocks(s, i + 1))
        return pages, starts

    _, starts = plan(None)
    pages, starts2 = plan(starts)  # same heights: the numbers do not move anything
    assert starts2 == starts
    return pages


_STYLE = {
    "h1": (16, "bold", "#000"),
    "h2": (13, "bold", "#000"),
    "h3": (9.5, "bold", "#000"),
    "p": (_TEXT_PT, "normal", "#1a1a1a"),
    "meta": (_TEXT_PT, "normal", "#555"),
    "note": (7.5, "normal", "#555"),
    "warn": (_TEXT_PT, "normal", "#8a5a00"),
    "error": (_TEXT_PT, "normal", "#b00020"),
}


@contextmanager
def _quiet_font_lookup() -> Iterator[None]:
    # Helvetica's regular face is "Medium" in its AFM file: matplotlib finds it for
    # weight "normal" but logs "Failed to find font weight normal ..." to stderr each time
    log = logging.getLogger("matplotlib.font_manager")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def _column_metrics(size_pt: float) -> tuple[float, float]:
    """(line pitch, first-baseline drop below the top) [pt] of multi-line text, va="top".

    Measured from matplotlib's own layout by the PDF renderer with the PDF's font
    (linespacing "normal": every line takes the font's ascent + descent + gap whatever its
    glyphs); the table rows are that pitch apart, so a column drawn as one text has its
    lines on the row grid.
    """
    import matplotlib
    from matplotlib.backends.backend_pdf import PdfFile, RendererPdf

    from wxops.reports.style import RC

    rc: Any = RC | PDF_RC
    with matplotlib.rc_context(rc), _quiet_font_lookup():
        fig = Figure(figsize=(2, 2), dpi=72)
        r = RendererPdf(PdfFile(io.BytesIO()), 72, 144, 144)
        t = fig.text(0, 1, "8\n8", fontsize=size_pt, linespacing="normal", va="top")
        (_, info, _) = t._get_layout(r)
    return info[0][2][1] - info[1][2][1], -info[0][2][1]


# table rows: the PDF font's own line pitch, so that a whole column can be one multi-line
# text artist (lines on the row grid whatever glyphs)
_ROW_PT, _ROW_DROP = _column_metrics(_TAB_PT)
_COL_METRICS: dict[float, tuple[float, float]] = {_TAB_PT: (_ROW_PT, _ROW_DROP)}
_PLAIN = set("\u2013\u2014\u00b7\u00b0\u00d7\u00b1\u2264\u2265\u2026\u221e")


def _plain(texts: list[str]) -> bool:
    """Text whose glyphs stay within the font's line box (ASCII and a few signs): such a
    column can be one multi-line text; others (accented capitals) are drawn cell by cell."""
    return all(ord(c) < 128 or c in _PLAIN for t in texts for c in t)


def _draw_table(fig: Figure, x0: float, y: float, d: dict) -> None:
    """Draw one table chunk with its top at ``y`` [pt from the bottom].

    Each column's body is ONE multi-line text artist (lines on the row grid), not one
    artist per cell: a 40-row table draws in a fraction of the time.
    """
    W, H = PAGE_W_IN * 72, PAGE_H_IN * 72
    xs = np.concatenate([[x0], x0 + np.cumsum(d["widths"])])
    if d["part"]:
        fig.text(
            xs[-1] / W, (y - _PART_PT + 2) / H, d["part"], fontsize=6, ha="right", color="#777"
        )
        y -= _PART_PT
    hdr = d["header"]
    n_hdr = max(len(h) for h in hdr) if hdr else 1  # header lines (wrapped)
    head_h = _ROW_PT * n_hdr
    fig.patches.append(
        Rectangle(
            (xs[0] / W, (y - head_h) / H),
            (xs[-1] - xs[0]) / W,
            head_h / H,
            transform=fig.transFigure,
            color="#e6e6e6",
            lw=0,
        )
    )
    if _TAB_PT not in _COL_METRICS:
        _COL_METRICS[_TAB_PT] = _column_metrics(_TAB_PT)
    pitch, drop = _COL_METRICS[_TAB_PT]
    if abs(pitch - _ROW_PT) > 0.05:  # another font: draw one text per cell instead
        pitch = 0.0
    body_top = y - head_h
    rows = d["rows"]
    for j in range(len(hdr)):
        left = d["left"][j]
        xt = (xs[j] + 3 if left else xs[j + 1] - 3) / W
        kw: dict[str, Any] = {
            "fontsize": _TAB_PT,
            "ha": "left" if left else "right",
            "va": "top",
            "multialignment": "left" if left else "right",
            "linespacing": "normal",
        }
        # header lines: bottom-aligned in the header band
        lines = [""] * (n_hdr - len(hdr[j])) + list(hdr[j])
        cells = [r[j] for r in rows]
        if pitch and _plain(lines + cells):
            fig.text(xt, y / H, "\n".join(lines), weight="bold", **kw)
            if cells:
                fig.text(xt, body_top / H, "\n".join(cells), **kw)
        else:
            kw["va"] = "baseline"
            for i, text in enumerate(lines):
                fig.text(xt, (y - i * _ROW_PT - drop) / H, text, weight="bold", **kw)
            for i, text in enumerate(cells):
                fig.text(xt, (body_top - i * _ROW_PT - drop) / H, text, **kw)
        if d["shade"] is not None:
            for i in range(len(rows)):
                if d["shade"][i][j]:
                    top = body_top - i * _ROW_PT
                    fig.patches.append(
                        Rectangle(
                            (xs[j] / W, (top - _ROW_PT) / H),
                            (xs[j + 1] - xs[j]) / W,
                            _ROW_PT / H,
                            transform=fig.transFigure,
                            color="#cfe8cf",
                            lw=0,
                        )
                    )
    fig.add_artist(_hline(xs[0] / W, xs[-1] / W, y / H, lw=0.8))
    for k in range(len(rows) + 1):
        yy = (body_top - k * _ROW_PT) / H
        fig.add_artist(_hline(xs[0] / W, xs[-1] / W, yy, lw=0.4 if 0 < k < len(rows) else 0.8))


def _hline(x0: float, x1: float, y: float, lw: float):
    from matplotlib.lines import Line2D

    return Line2D([x0, x1], [y, y], color="#888", lw=lw)


def _draw_page(page: Page, footer: str) -> Figure:
    fig = Figure(figsize=(PAGE_W_IN, PAGE_H_IN))
    W, H = PAGE_W_IN * 72, PAGE_H_IN * 72
    y = H - _MARGIN_PT
    for b in page.blocks:
        if b.kind in _STYLE:
            size, weight, color = _STYLE[b.kind]
            fig.text(
                _MARGIN_PT / W,
                (y - b.height * 0.8) / H,
                b.data,
                fontsize=size,
                weight=weight,
                color=color,
                ha="left",
                va="baseline",
            )
        elif b.kind == "toc":
            text, label = b.data  # "page 3"; not ``page``, the Page being drawn
            base = (y - b.height * 0.8) / H
            fig.text(_MARGIN_PT / W, base, text, fontsize=_TEXT_PT, ha="left", va="baseline")
            fig.text(
                (_MARGIN_PT + 0.6 * _W_PT) / W,
                base,
                label,
                fontsize=_TEXT_PT,
                ha="right",
                va="baseline",
                color="#555",
            )
        elif b.kind == "table":
            _draw_table(fig, _MARGIN_PT, y, b.data)
        elif b.kind == "figure":
            d = b.data
            x0 = _MARGIN_PT + (_W_PT - d["w"]) / 2  # centred when narrower than the text
            ax = fig.add_axes((x0 / W, (y - d["h"]) / H, d["w"] / W, d["h"] / H))
            ax.imshow(d["img"], interpolation="none", aspect="auto")  # embedded as rendered
            ax.set_axis_off()
            for i, line in enumerate(d["caption"]):
                fig.text(
                    _MARGIN_PT / W,
                    (y - d["h"] - 11 - i * _CAP_LINE_PT) / H,
                    line,
                    fontsize=_CAP_SIZE_PT,
                    color="#555",
                )
        y -= b.height
    fig.text(0.5, 22 / H, footer, fontsize=7, color="#777", ha="center")
    return fig


def render_pdf(report: Report) -> bytes:
    """The report as a PDF document (bytes); deterministic for the same content."""
    import matplotlib

    for s in report.sections:  # every raster first, in the figures' own style (not PDF_RC)
        for f in s.figures:
            f.rgba()
    with styled(), matplotlib.rc_context(PDF_RC), _quiet_font_lookup():
        pages = page_plan(report)
        buf = io.BytesIO()
        with PdfPages(buf, metadata=pdf_metadata(report.title)) as pdf:
            for n, page in enumerate(pages, 1):
                fig = _draw_page(page, f"{report.caption} \u2014 page {n} of {len(pages)}")
                pdf.savefig(fig)
                fig.clear()
    return buf.getvalue()
