"""The report's content model: a Report is a list of Sections of text, tables and figures.

Sections are built once (:mod:`wxops.reports.build`) and rendered by each writer
(:mod:`wxops.reports.html`, :mod:`wxops.reports.pdf`, :mod:`wxops.reports.tables`) from the same
objects, so HTML, PDF and the workbook always show the same numbers.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
from matplotlib.figure import Figure

__all__ = ["FigureItem", "Report", "Section", "Table", "slug"]


def slug(text: str) -> str:
    """A short identifier (``a-z0-9_``) for anchors, sheet and file names."""
    s = re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")
    return s or "x"


@dataclass
class Table:
    """One table of a section.

    Attributes
    ----------
    name : identifier, unique in the report once prefixed by its section (CSV/sheet name).
    title : heading shown above the table.
    frame : the data; rendered as it is (index shown when it is not a RangeIndex).
    note : text under the table (units, conventions, source of the numbers).
    shade : optional boolean frame aligned with ``frame`` (same index/columns):
        cells shown shaded (e.g. operable cells of a scatter diagram).
    floatfmt : format of float cells (``"{:.3g}"`` style format string).
    export_only : only in the workbook/CSV (long detail tables), not in HTML/PDF.
    zero_blank : display exact zeros as empty cells (HTML/PDF only; exports keep the 0).
    """

    name: str
    title: str
    frame: pd.DataFrame
    note: str = ""
    shade: pd.DataFrame | None = None
    floatfmt: str = "{:.4g}"
    export_only: bool = False
    formats: dict[str, str] = field(default_factory=dict)  # column -> format, over floatfmt
    zero_blank: bool = False  # show exact zeros as empty cells (scatter tables: no sea state there)
    #: a column of in-page anchors: the HTML links each row's first cell there; not displayed
    link_column: str | None = None

    def display_frame(self) -> pd.DataFrame:
        """The frame the writers show (without the link column)."""
        return self.frame.drop(columns=[self.link_column]) if self.link_column else self.frame

    def links(self) -> list[str] | None:
        return self.frame[self.link_column].tolist() if self.link_column else None

    def show_index(self) -> bool:
        return not isinstance(self.frame.index, pd.RangeIndex)


@dataclass
class FigureItem:
    """One figure of a section: a matplotlib Figure with a title and a caption line.

    ``source`` is the Figure, or a function of no arguments that makes it (for example
    ``functools.partial(monthly_distribution_figure, df, "hs", caption)``). A function is
    called once, where the figure is first needed: with the figure workers of
    :mod:`wxops.reports.render` that is in a worker, so the figure's construction (its axes,
    artists and any computation of the plot function) runs there too, beside the drawing,
    while the report process builds the next sections. The function's inputs must not be
    changed after the item is made.
    """

    name: str
    title: str
    source: Figure | Callable[[], Figure]
    note: str = ""
    #: drawings made ahead (:mod:`wxops.reports.render`): ``"svg"`` text, ``"rgba"`` array,
    #: ``"png"`` bytes
    rendered: dict[str, Any] = field(default_factory=dict, repr=False)
    #: the FigureRenderer drawing this figure ahead, until it has delivered the drawings
    renderer: Any = field(default=None, repr=False, compare=False)

    @property
    def figure(self) -> Figure:
        """The matplotlib Figure (made now when ``source`` is a function)."""
        if not isinstance(self.source, Figure):
            self.source = self.source()
        return self.source

    @property
    def made(self) -> bool:
        """Whether the Figure exists in this process."""
        return isinstance(self.source, Figure)

    def _drawing(self, fmt: str) -> Any:
        """One drawing: made ahead by a figure worker (waited for if still being drawn), or now."""
        if fmt not in self.rendered and self.renderer is not None:
            self.renderer.wait_for(self)
        if fmt not in self.rendered:
            from wxops.reports.render import render_item

            self.rendered.update(render_item(self, (fmt,)))
        return self.rendered[fmt]

    def svg(self) -> str:
        """The figure as SVG text (drawn ahead, or now)."""
        return self._drawing("svg")

    def rgba(self):
        """The figure as an RGBA array at the PDF's resolution (drawn ahead, or now)."""
        return self._drawing("rgba")

    def png(self) -> bytes:
        """The figure as PNG bytes: the PDF's raster, encoded (drawn ahead, or now)."""
        return self._drawing("png")


@dataclass
class Section:
    """A rendered report section.

    ``error`` is set (and the content may be empty) when the section failed
    and the report was built with ``keep_going``; ``warnings`` are shown in a
    box at the top (e.g. the record-length warnings of docs/methods.md 3).
    """

    key: str
    title: str
    text: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[FigureItem] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    html_extra: str = ""  # trusted, self-contained HTML fragment (e.g. the go/no-go banner)
    #: headline numbers for the summary page (see :mod:`wxops.reports.summary`), not rendered here
    results: dict[str, Any] = field(default_factory=dict)

    @property
    def anchor(self) -> str:
        return slug(self.key)


@dataclass
class Report:
    """A built report: title, site, a caption (site and data span) and its sections."""

    title: str
    site: str
    caption: str
    sections: list[Section] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)
    renderer: Any = field(default=None, repr=False)  # FigureRenderer drawing ahead, if any
    #: figures in the HTML: ``"png"`` (the PDF's raster, 150 dpi) or ``"svg"`` (inline vector)
    html_figures: str = "png"

    def _collect(self) -> None:
        if self.renderer is not None:
            self.renderer.collect()
            self.renderer = None

    def section(self, key: str) -> Section:
        """The section with ``key`` (KeyError if absent)."""
        for s in self.sections:
            if s.key == key:
                return s
        raise KeyError(key)

    def tables(self) -> list[tuple[Section, Table]]:
        """Every table with its section, in report order."""
        return [(s, t) for s in self.sections for t in s.tables]

    def failed(self) -> list[Section]:
        """Sections that failed (rendered with their error in place)."""
        return [s for s in self.sections if s.error]

    # -- rendering (the writers are imported lazily: HTML alone needs no PDF code) --
    def html(self) -> str:
        """The self-contained HTML page (str)."""
        from wxops.reports.html import render_html

        self._collect()
        return render_html(self)

    def pdf(self) -> bytes:
        """The PDF document (bytes)."""
        from wxops.reports.pdf import render_pdf

        self._collect()
        return render_pdf(self)

    def excel(self) -> bytes:
        """Every table as one Excel workbook (bytes, .xlsx)."""
        from wxops.reports.tables import excel_bytes

        return excel_bytes(self)

    def csv(self) -> dict[str, str]:
        """Every table as CSV text, keyed by file name (``section__table.csv``)."""
        from wxops.reports.tables import csv_texts

        return csv_texts(self)

    # Explicit writers for callers that want files (the CLI and ``wxops demo``).
    def to_html(self, path: str | Path) -> Path:
        p = Path(path)
        p.write_text(self.html(), encoding="utf-8")
        return p

    def to_pdf(self, path: str | Path) -> Path:
        p = Path(path)
        p.write_bytes(self.pdf())
        return p

    def to_excel(self, path: str | Path) -> Path:
        p = Path(path)
        p.write_bytes(self.excel())
        return p

    def to_csv(self, folder: str | Path) -> list[Path]:
        d = Path(folder)
        d.mkdir(parents=True, exist_ok=True)
        out = []
        for name, text in self.csv().items():
            (d / name).write_text(text, encoding="utf-8")
            out.append(d / name)
        return out

    def close(self) -> None:
        """Release the figures' memory (call when done rendering)."""
        self._collect()
        for s in self.sections:
            for f in s.figures:
                if f.made:
                    f.figure.clear()
                f.rendered.clear()
