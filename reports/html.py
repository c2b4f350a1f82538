"""One self-contained HTML page: CSS inline, figures embedded, no network requests.

Nothing in the page points outside it: no scripts, no fonts, no stylesheets,
no images by URL; links are in-page anchors only. Figures are the PDF's
150 dpi rasters as ``data:`` PNGs (one drawing per figure for both outputs),
or with ``html_figures="svg"`` inline SVG with their element ids prefixed per
figure (matplotlib reuses glyph and clip ids across figures; duplicate ids
would be invalid HTML).
"""

from __future__ import annotations

import base64
import html
import re
import struct

from wxops.reports.cells import frame_rows
from wxops.reports.model import FigureItem, Report, Section, Table, slug
from wxops.reports.render import FIG_DPI

__all__ = ["CSS", "figure_html", "page", "render_html", "table_html"]

CSS = """
:root { --ink:#1a1a1a; --muted:#555; --rule:#bbb; --shade:#cfe8cf; --bad:#f6d5d0; --warn:#fff4cc; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", Verdana, Arial, sans-serif; color: var(--ink); margin: 0 auto;
       max-width: 1100px; padding: 1.2em 1.6em; font-size: 10pt; line-height: 1.4; }
h1 { font-size: 17pt; margin: 0 0 .2em 0; }
h2 { font-size: 13pt; border-bottom: 1.5px solid var(--ink); padding-bottom: .15em; margin-top: 1.6em; }
h3 { font-size: 10.5pt; margin: 1.1em 0 .3em 0; }
p.caption, .meta { color: var(--muted); font-size: 8.5pt; }
nav ol { columns: 2; font-size: 9pt; }
a { color: #0b4f8a; }
table { border-collapse: collapse; margin: .3em 0 .2em 0; font-size: 8pt; }
th, td { border: 1px solid var(--rule); padding: 1px 5px; text-align: right; white-space: nowrap; }
th { background: #eee; }
td.txt, th.txt { text-align: left; white-space: normal; }
td.shade { background: var(--shade); }
.tablewrap { overflow-x: auto; max-width: 100%; }
.note { color: var(--muted); font-size: 8pt; margin: .1em 0 .8em 0; }
figure { margin: .6em 0 1em 0; page-break-inside: avoid; break-inside: avoid; }
figure svg, figure img { max-width: 100%; height: auto; }
figcaption { font-size: 8.5pt; color: var(--muted); }
.warnings { background: var(--warn); border-left: 4px solid #d9a400; padding: .4em .8em; margin: .5em 0; }
.error { background: var(--bad); border-left: 4px solid #b00020; padding: .4em .8em; margin: .5em 0;
         white-space: pre-wrap; font-family: "DejaVu Sans Mono", monospace; font-size: 8.5pt; }
.decision { font-size: 20pt; font-weight: bold; padding: .2em .6em; display: inline-block; border: 3px solid; }
.decision.go { color: #1b5e20; border-color: #1b5e20; background: #e6f4e6; }
.decision.nogo { color: #b00020; border-color: #b00020; background: #fbe9e7; }
@media print {
  body { max-width: none; padding: 0; font-size: 9pt; }
  nav { display: none; }
  section.report-section { page-break-before: always; break-before: page; }
  section.report-section:first-of-type { page-break-before: avoid; break-before: avoid; }
  a { color: inherit; text-decoration: none; }
  .tablewrap { overflow: visible; }
  /* wide tables must fit the paper: smaller type, tighter cells, long headers may wrap */
  table { font-size: 6.5pt; }
  th, td { padding: 0 2px; }
  th { white-space: normal; overflow-wrap: anywhere; }
  tr { break-inside: avoid; }
  h3 { break-after: avoid; }
}
"""

_ID_RE = re.compile(r'\bid="([^"]+)"')
_REF_RE = re.compile(r'(xlink:href|href)="#([^"]+)"')
_URL_RE = re.compile(r"url\(#([^)]+)\)")


def _esc(text: str) -> str:
    return html.escape(str(text), quote=True)


def _scoped_svg(svg: str, prefix: str) -> str:
    """Prefix every id (and reference to it) in one SVG, so several SVGs share a page safely."""
    svg = _ID_RE.sub(lambda m: f'id="{prefix}{m.group(1)}"', svg)
    svg = _REF_RE.sub(lambda m: f'{m.group(1)}="#{prefix}{m.group(2)}"', svg)
    return _URL_RE.sub(lambda m: f"url(#{prefix}{m.group(1)})", svg)


def table_html(table: Table, anchor: str = "", known: set[str] | None = None) -> str:
    """A table as HTML (header, body, shaded cells, title and note).

    A table with a ``link_column`` links each row's first cell to that anchor (when it is
    one of the ``known`` ids of the page).
    """
    show_index = table.show_index()
    frame = table.display_frame()
    links = table.links()
    header, body = frame_rows(frame, table.floatfmt, show_index, table.formats, table.zero_blank)
    numeric = [True] * len(header)
    if show_index:
        numeric[0] = False
    for j, col in enumerate(frame.columns):
        k = j + (1 if show_index else 0)
        numeric[k] = bool(frame[col].dtype.kind in "ifub")
    shade = (
        table.shade.reindex_like(frame).fillna(False).to_numpy(dtype=bool)
        if table.shade is not None
        else None
    )
    out = [
        f'<h3 id="{_esc(anchor)}">{_esc(table.title)}</h3>'
        if anchor
        else f"<h3>{_esc(table.title)}</h3>",
        '<div class="tablewrap"><table>',
        "<thead><tr>",
    ]
    # each header says its field name on hover: the name of the column in the CSV
    fields = ([str(frame.index.name or "")] if show_index else []) + [str(c) for c in frame.columns]
    out += [
        f'<th class="{"" if numeric[k] else "txt"}"'
        + (f' title="{_esc(f)}"' if f and f != h else "")
        + f">{_esc(h)}</th>"
        for k, (h, f) in enumerate(zip(header, fields))
    ]
    out.append("</tr></thead><tbody>")
    for i, row in enumerate(body):
        cells = []
        for k, v in enumerate(row):
            cls = [] if numeric[k] else ["txt"]
            j = k - (1 if show_index else 0)
            if shade is not None and j >= 0 and shade[i, j]:
                cls.append("shade")
            c = f' class="{" ".join(cls)}"' if cls else ""
            text = _esc(v)
            if k == 0 and links and links[i] and (known is None or links[i] in known):
                text = f'<a href="#{_esc(links[i])}">{text}</a>'
            cells.append(f"<td{c}>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table></div>")
    if table.note:
        out.append(f'<p class="note">{_esc(table.note)}</p>')
    return "\n".join(out)


def figure_html(item: FigureItem, prefix: str, kind: str = "png") -> str:
    """A figure with its title and note: an embedded PNG (``kind="png"``) or inline SVG."""
    cap = _esc(item.title) + (f" \u2014 {_esc(item.note)}" if item.note else "")
    if kind == "svg":
        body = _scoped_svg(item.svg(), prefix)
    else:
        h, w = item.rgba().shape[:2] if "rgba" in item.rendered else _png_size(item.png())
        # shown at the figure's size in inches (CSS px = 1/96 in), shrunk to fit narrow screens
        scale = 96.0 / FIG_DPI
        body = (
            f'<img src="data:image/png;base64,{base64.b64encode(item.png()).decode("ascii")}" '
            f'width="{round(w * scale)}" height="{round(h * scale)}" alt="{_esc(item.title)}">'
        )
    return f'<figure id="{_esc(prefix.rstrip("-"))}">{body}<figcaption>{cap}</figcaption></figure>'


def _png_size(png: bytes) -> tuple[int, int]:
    """(height, width) [px] from a PNG's IHDR chunk."""
    w, h = struct.unpack(">II", png[16:24])
    return h, w


def section_html(
    section: Section, number: int, known: set[str] | None = None, figures: str = "png"
) -> str:
    """One section: heading, warnings, error (if it failed), text, extra, tables, figures."""
    a = section.anchor
    out = [
        f'<section class="report-section" id="sec-{a}">',
        f"<h2>{number}. {_esc(section.title)}</h2>",
    ]
    if section.warnings:
        out.append(
            '<div class="warnings"><strong>Warnings</strong><ul>'
            + "".join(f"<li>{_esc(w)}</li>" for w in section.warnings)
            + "</ul></div>"
        )
    if section.error:
        out.append(
            f'<div class="error"><strong>This section failed:</strong>\n{_esc(section.error)}</div>'
        )
    if section.html_extra:
        out.append(section.html_extra)
    out += [f"<p>{_esc(t)}</p>" for t in section.text]
    for t in section.tables:
        if t.export_only:
            continue
        out.append(table_html(t, f"tab-{a}-{slug(t.name)}", known))
    for k, f in enumerate(section.figures):
        out.append(figure_html(f, f"fig-{a}-{k}-", figures))
    out.append("</section>")
    return "\n".join(out)


def page(title: str, body: str) -> str:
    """Wrap a body in a complete, self-contained HTML document."""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_esc(title)}</title><style>{CSS}</style></head>\n<body>\n{body}\n</body></html>\n"
    )


def render_html(report: Report) -> str:
    """The whole report as one self-contained HTML document (str)."""
    head = [f"<header><h1>{_esc(report.title)}</h1>", f'<p class="meta">{_esc(report.caption)}</p>']
    for k, v in report.meta.items():
        head.append(f'<p class="meta">{_esc(k)}: {_esc(v)}</p>')
    head.append("</header>")
    toc = ["<nav><ol>"] + [
        f'<li><a href="#sec-{s.anchor}">{_esc(s.title)}</a>'
        + (" (failed)" if s.error else "")
        + "</li>"
        for s in report.sections
    ]
    toc.append("</ol></nav>")
    known = {f"sec-{s.anchor}" for s in report.sections} | {
        f"tab-{s.anchor}-{slug(t.name)}"
        for s in report.sections
        for t in s.tables
        if not t.export_only
    }
    sections = [
        section_html(s, i + 1, known, report.html_figures) for i, s in enumerate(report.sections)
    ]
    return page(report.title, "\n".join(head + toc + sections))
