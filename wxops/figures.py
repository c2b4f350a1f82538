"""Figures the CLI writes to files, saved with their words inside (``--sweep-plot``, ``synth check
--plots``): a committed image can then be checked against what the code draws now by its words
(titles, axis labels, legend entries, captions), not by its pixels, which change with fonts and
library versions while a figure says the same thing.

``tests/readme_tour.py`` compares the words of every image the tour writes under ``docs/img/``
with the committed image of the same name (and ``--update`` replaces a committed image whose
words or size changed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["figure_words", "save_figure", "WORDS_KEY"]

#: the PNG text chunk (tEXt keyword) that holds a figure's words; SVG's metadata key is the same
WORDS_KEY = "Description"
#: between two pieces of text of a figure
SEPARATOR = " | "


def figure_words(fig: Any) -> str:
    """The figure's words, in drawing order: figure titles and captions, then per axes its titles,
    axis labels, texts and legend entries (tick labels are left out: they are the data's).
    """
    texts: list[Any] = [
        getattr(fig, name, None) for name in ("_suptitle", "_supxlabel", "_supylabel")
    ]
    texts += list(fig.texts)
    for ax in fig.axes:
        texts += [ax._left_title, ax.title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
        texts += list(ax.texts)
        legend = ax.get_legend()
        if legend is not None:
            texts += [legend.get_title(), *legend.get_texts()]
    words: list[str] = []
    for t in texts:
        if t is None or not t.get_visible():
            continue
        s = " ".join(t.get_text().split())
        if s and s not in words:
            words.append(s)
    return SEPARATOR.join(words)


def save_figure(fig: Any, path: str | Path, **savefig: Any) -> None:
    """``fig.savefig(path, **savefig)`` with the figure's words in the file (PNG, SVG: the
    ``Description`` entry; PDF: ``Subject``) and no software-version chunk, so the same figure
    gives the same file on any machine with the same libraries.

    Raises
    ------
    OSError : the file cannot be written (the caller names the option).
    """
    suffix = Path(path).suffix.lower()
    words = figure_words(fig)
    meta: dict[str, Any] = {}
    if suffix == ".png":
        meta = {"Software": None, WORDS_KEY: words}
    elif suffix == ".svg":
        meta = {WORDS_KEY: words, "Date": None}
    elif suffix == ".pdf":
        meta = {"Subject": words, "CreationDate": None}
    fig.savefig(path, metadata=meta or None, **savefig)
