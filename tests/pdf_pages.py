"""What is on each page of a PDF, read from the PDF's own content streams (no PDF library).

The report's PDF (matplotlib's PDF backend) is plain PDF 1.4: pages listed in the
``/Pages`` object's ``/Kids``, each page's content one Flate-compressed stream of path,
text (``BT .. Td/Tm .. Tj ET``) and image (``cm .. Do``) operators. This reader follows the
graphics state (``q``/``Q``/``cm``) and the text position, and reports for every page the
vertical extent of what is drawn and the text set in each font size: enough to tell how
full a page is and where the chapters start, independently of the code that laid the pages
out. It reads what matplotlib writes, not every PDF.
"""

from __future__ import annotations

import re
import zlib
from dataclasses import dataclass, field

__all__ = ["PdfPage", "fill_fraction", "pdf_pages"]

_OBJ = re.compile(rb"(?s)(\d+) 0 obj\s*(.*?)endobj")
_TOKEN = re.compile(rb"\((?:\\.|[^\\)])*\)|<[0-9A-Fa-f\s]*>|\[|\]|/[^\s/\[\]()<>]+|[^\s/\[\]()<>]+")


@dataclass
class PdfPage:
    """One page: its height [pt], the y extents of every mark [pt from the bottom] and its text."""

    height: float
    width: float
    #: (y_low, y_high) of every path, image and text run, page background excluded [pt]
    marks: list[tuple[float, float]] = field(default_factory=list)
    #: (font size [pt], baseline y [pt], text) of every text run
    texts: list[tuple[float, float, str]] = field(default_factory=list)


def _objects(pdf: bytes) -> dict[int, bytes]:
    return {int(m.group(1)): m.group(2) for m in _OBJ.finditer(pdf)}


def _stream(obj: bytes) -> bytes:
    m = re.search(rb"(?s)stream\r?\n(.*)endstream", obj)
    if m is None:
        raise ValueError("no stream in the object")
    data = m.group(1)
    return zlib.decompress(data) if b"/FlateDecode" in obj else data


def _mul(a: tuple, b: tuple) -> tuple:
    """The product of two PDF matrices [a b c d e f] (``a`` applied first)."""
    a0, a1, a2, a3, a4, a5 = a
    b0, b1, b2, b3, b4, b5 = b
    return (
        a0 * b0 + a1 * b2,
        a0 * b1 + a1 * b3,
        a2 * b0 + a3 * b2,
        a2 * b1 + a3 * b3,
        a4 * b0 + a5 * b2 + b4,
        a4 * b1 + a5 * b3 + b5,
    )


def _y(m: tuple, x: float, y: float) -> float:
    return m[1] * x + m[3] * y + m[5]


def _string(tok: bytes) -> str:
    if tok.startswith(b"("):
        s = re.sub(rb"\\([()\\])", rb"\1", tok[1:-1])
        return s.decode("latin-1")
    return ""


def _read_content(content: bytes, page: PdfPage) -> None:
    ident = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    ctm, stack = ident, []
    args: list[bytes] = []
    text_m, font_size = ident, 0.0
    area = page.width * page.height
    path_xy: list[tuple[float, float]] = []  # the current path's points (user space)
    for tok in _TOKEN.findall(content):
        if tok[:1] in b"(<[]/" or re.fullmatch(rb"[-+]?[\d.]+", tok):
            args.append(tok)
            continue
        op = tok
        nums = []
        for a in args:
            try:
                nums.append(float(a))
            except ValueError:
                pass
        if op == b"q":
            stack.append(ctm)
        elif op == b"Q":
            ctm = stack.pop() if stack else ident
        elif op == b"cm" and len(nums) >= 6:
            ctm = _mul(tuple(nums[-6:]), ctm)
        elif op in (b"m", b"l") and len(nums) >= 2:
            path_xy.append((nums[-2], nums[-1]))
        elif op == b"c" and len(nums) >= 6:
            path_xy += [(nums[-6], nums[-5]), (nums[-4], nums[-3]), (nums[-2], nums[-1])]
        elif op == b"re" and len(nums) >= 4:
            x, y, w, h = nums[-4:]
            path_xy += [(x, y), (x + w, y + h)]
        elif op in (b"S", b"s", b"f", b"F", b"f*", b"B", b"B*", b"b", b"b*"):
            if path_xy:
                xs = [ctm[0] * x + ctm[2] * y + ctm[4] for x, y in path_xy]
                ys = [_y(ctm, x, y) for x, y in path_xy]
                covers = (max(xs) - min(xs)) * (max(ys) - min(ys)) > 0.9 * area
                if not covers:  # the white page background is not a mark
                    page.marks.append((min(ys), max(ys)))
            path_xy = []
        elif op == b"n" or op == b"W" or op == b"W*":
            if op == b"n":
                path_xy = []  # a clipping path draws nothing
        elif op == b"BT":
            text_m = ident
        elif op == b"Tf" and nums:
            font_size = nums[-1]
        elif op == b"Td" and len(nums) >= 2:
            text_m = _mul((1.0, 0.0, 0.0, 1.0, nums[-2], nums[-1]), text_m)
        elif op == b"Tm" and len(nums) >= 6:
            text_m = tuple(nums[-6:])
        elif op in (b"Tj", b"TJ", b"'", b'"'):
            m = _mul(text_m, ctm)
            base = _y(m, 0.0, 0.0)
            scale = (m[2] ** 2 + m[3] ** 2) ** 0.5 or 1.0
            size = font_size * scale
            text = "".join(_string(a) for a in args)
            # descenders to ascenders of the run (Helvetica: -0.21 .. 0.72 em)
            page.marks.append((base - 0.21 * size, base + 0.72 * size))
            page.texts.append((size, base, text))
        elif op == b"Do":
            ys = [_y(ctm, 0.0, 0.0), _y(ctm, 0.0, 1.0), _y(ctm, 1.0, 0.0), _y(ctm, 1.0, 1.0)]
            page.marks.append((min(ys), max(ys)))
        args = []


def pdf_pages(pdf: bytes) -> list[PdfPage]:
    """The pages of a PDF document written by matplotlib, in order."""
    objs = _objects(pdf)
    root = next(v for v in objs.values() if re.search(rb"/Type\s*/Pages\b", v))
    kids = [int(k) for k in re.findall(rb"(\d+) 0 R", root.split(b"/Kids", 1)[1].split(b"]")[0])]
    pages = []
    for k in kids:
        obj = objs[k]
        box = [float(v) for v in re.search(rb"/MediaBox\s*\[([^\]]*)\]", obj).group(1).split()]
        page = PdfPage(height=box[3] - box[1], width=box[2] - box[0])
        contents = re.search(rb"/Contents\s+(\d+) 0 R", obj)
        if contents is not None:
            _read_content(_stream(objs[int(contents.group(1))]), page)
        pages.append(page)
    return pages


def fill_fraction(page: PdfPage, top: float, bottom: float) -> float:
    """How far down the text area ``bottom`` .. ``top`` [pt from the bottom] the page's marks
    reach, 0 (empty) to 1 (to the bottom margin); marks below ``bottom`` (the footer) ignored."""
    lows = [lo for lo, hi in page.marks if hi > bottom]
    if not lows:
        return 0.0
    return min(1.0, max(0.0, (top - min(lows)) / (top - bottom)))
