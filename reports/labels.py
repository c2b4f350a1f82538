"""Column headers a client reads: ``wait_p90_h`` -> ``Wait P90 [h]``, in ONE place.

The HTML, the PDF and the workbook show :func:`header_label` of every column; the CSV
(and the JSON of the commands) keep the field names, which scripts read. A label is made
from the field name alone: its unit suffix (``_h``, ``_m``, ``_pct``, ...) becomes the unit in
brackets, variable names of the registry (:data:`wxops.weather.variables.VARIABLES`) their
symbol or words, statistics their usual spelling (``p90`` -> ``P90``, ``p_window`` ->
``P(window)``), and the first letter is capitalised. A column that is already a label
(spaces, brackets, ``2-3`` bins) is shown as it is.
"""

from __future__ import annotations

import re

from wxops.weather.variables import VARIABLES

__all__ = ["SYMBOLS", "UNIT_SUFFIXES", "header_label", "is_money"]

#: field-name suffix -> unit shown in brackets
UNIT_SUFFIXES: dict[str, str] = {
    "h": "h",
    "d": "days",
    "m": "m",
    "s": "s",
    "y": "years",
    "pct": "%",
    "deg": "deg",
    "mps": "m/s",
    "eur": "EUR",
    "usd": "USD",
    "nok": "NOK",
    "t": "t",
    "bytes": "bytes",
    "km": "km",
}
#: symbols of the wave variables of the registry (:data:`wxops.weather.variables.VARIABLES`,
#: DNV-RP-H103 spelling); the other variables read as their words (``wave_dir``: wave direction)
SYMBOLS = {"hs": "Hs", "tp": "Tp", "tz": "Tz", "tm01": "Tm01"}
#: words of field names that are spelt otherwise on paper
_WORDS = {
    "dir": "direction",
    "ci": "CI",
    "ks": "KS",
    "pot": "POT",
    "wow": "WoW",
    "qc": "QC",
    "sha256": "SHA-256",
    "fhs": "FHS",
    "mle": "MLE",
    "co2": "CO2",
    "crit": "critical",
    "wc": "Weibull (calm)",
    "weibull": "Weibull",
    "graham": "Graham",
}
#: the registry's CF units as written in a header
_CF_UNITS = {"m s-1": "m/s", "degree": "deg"}
#: phrases of two or more words (matched before the single words)
_PHRASES = {
    ("op", "lim"): "OP_LIM",
    ("op", "wf"): "OP_WF",
    ("t", "r"): "T_R",
    ("tau", "c"): "calm duration",
    ("tau", "s"): "storm duration",
    ("wind", "sea"): "wind-sea",
}
_PCTL = re.compile(r"p(\d{1,2}(?:\.\d+)?)")
_NUM_UNIT = re.compile(r"(\d+(?:\.\d+)?)(h|m|y|pct)")
_MONEY = re.compile(r"(^|_)(cost|price|rate_eur|eur|usd|nok)(_|$)")
_MONEY_UNITS = {"eur", "usd", "nok"}


def is_money(field: str) -> bool:
    """Whether a column holds money (costs, prices): shown with thousands separators."""
    return bool(_MONEY.search(str(field).lower()))


def _word(tok: str) -> str:
    if tok in SYMBOLS:
        return SYMBOLS[tok]
    if tok in _WORDS:
        return _WORDS[tok]
    if m := _PCTL.fullmatch(tok):
        return f"P{m.group(1)}"
    if m := _NUM_UNIT.fullmatch(tok):  # 12h -> 12 h, 100m -> 100 m, 5pct -> 5 %
        unit = UNIT_SUFFIXES.get(m.group(2), m.group(2))
        return f"{m.group(1)} {'y' if unit == 'years' else unit}"
    return tok


def _words(tokens: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(tokens):
        pair = tuple(tokens[i : i + 2])
        if len(pair) == 2 and pair in _PHRASES:
            out.append(_PHRASES[pair])  # type: ignore[index]
            i += 2
            continue
        out.append(_word(tokens[i]))
        i += 1
    return out


def _variable(name: str) -> str:
    words = " ".join(_words([t for t in name.split("_") if t]))
    return words[0].upper() + words[1:] if words[:1].islower() else words


def header_label(field: object) -> str:
    """The header a reader sees for the column ``field`` (a field name, or already a label).

    ``wait_p90_h`` -> ``Wait P90 [h]``; ``hs_max_m`` -> ``Hs max [m]``; ``p_window_12h``
    -> ``P(window) 12 h``; ``tau_c_h_p10`` -> ``Calm duration P10 [h]``; ``coverage_pct`` ->
    ``Coverage [%]``; ``hs \\ tp`` and ``2-3`` are kept.
    """
    text = str(field)
    if text == "n":
        return "n"  # the count of a table's rows: the usual symbol
    if m := re.fullmatch(r"(\w+) \\ (\w+)", text):  # the corner of a scatter table: hs \ tp
        return f"{_variable(m.group(1))} \\ {_variable(m.group(2))}"
    if text in VARIABLES:  # a bare variable: its symbol or words, and the registry's units
        units = VARIABLES[text].units
        return f"{_variable(text)} [{_CF_UNITS.get(units, units)}]"
    if not text or not re.fullmatch(r"[A-Za-z0-9_.]+", text):
        return text  # already written for a reader (spaces, brackets, bins, signs)
    tokens = [t for t in text.split("_") if t]
    unit = ""
    # the unit is the last token, or the one before a statistic (tau_c_h_p10)
    if len(tokens) >= 2 and tokens[-1] in UNIT_SUFFIXES:
        unit = UNIT_SUFFIXES[tokens.pop()]
    elif len(tokens) >= 3 and tokens[-2] in UNIT_SUFFIXES and _PCTL.fullmatch(tokens[-1]):
        unit = UNIT_SUFFIXES[tokens.pop(-2)]
    if len(tokens) >= 2 and tokens[0] == "p" and not unit:
        # p_window_12h -> P(window) 12 h: a probability of the words up to a number
        rest = _words(tokens[1:])
        k = next((i for i, w in enumerate(rest) if w[:1].isdigit() or w[:1] == "P"), len(rest))
        words = [f"P({' '.join(rest[:k])})", *rest[k:]]
    elif len(tokens) >= 2 and tokens[0] == "n":
        words = _words(tokens[1:])  # n_starts -> Starts: a count of what follows
    else:
        words = _words(tokens)
    label = " ".join(words)
    if label[:1].islower():
        label = label[0].upper() + label[1:]
    return f"{label} [{unit}]" if unit else label
