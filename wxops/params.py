"""Validated click parameter types: every option value is checked where it enters.

One rule for the whole command line (``docs/reliability-service.md``):

* a VALUE that is wrong (not a number, NaN or infinite, outside its range, too many items,
  a time the store cannot hold, an output file of an unknown kind) is refused with one line
  ``error: --option: why, with the limit (got VALUE)`` and exit status 1, like every other
  bad input (:class:`~wxops.weather.errors.InputError`);
* the SHAPE of the command line (an unknown or missing option, a choice that is not one of
  the listed words, two options that exclude each other) stays click's usage error, exit 2.

The limits are module constants, named in each message and listed in the docs; they bound
what a small input can make the program allocate (bins, resamples, sectors, list lengths)
as well as what is physically meaningful.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

from wxops.operability.analyses import HS_STEP_MIN_M, T_STEP_MIN_S
from wxops.weather.analysis import (
    HS_MAX_M,
    MAX_BOOT,
    MAX_HOURS,
    MAX_ITEMS,
    MAX_SECTORS,
    NumbersError,
    interval_text,
    number_why,
    parse_numbers,
)
from wxops.weather.errors import InputError, show

__all__ = [
    "Float",
    "Int",
    "FloatList",
    "Time",
    "OutputFile",
    "HISTORY_MAX_ROWS",
    "MAX_HOURS",
    "MAX_LIST",
    "MAX_BOOT",
    "MAX_SECTORS",
    "HS_MAX_M",
    "HS_STEP_MIN_M",
    "T_STEP_MIN_S",
    "TIME_MIN",
    "TIME_MAX",
]

#: longest duration, gap, separation or deadline an option accepts [h] (ten years); most items
#: in a comma-separated list option; largest Hs threshold or limit [m] (wxops.weather.analysis:
#: the bounds every face shares)
MAX_LIST = MAX_ITEMS
#: most rows ``history --limit`` returns
HISTORY_MAX_ROWS = 100_000
#: times the store can hold (pandas' nanosecond range, to the day)
TIME_MIN, TIME_MAX = "1677-09-22", "2262-04-11"


def _opt(param: click.Parameter | None) -> str:
    if param is None:
        return "value"
    opts = getattr(param, "opts", None) or []
    return max(opts, key=len) if opts else (param.human_readable_name or str(param.name))


def _refuse(param: click.Parameter | None, why: str, value: Any) -> InputError:
    return InputError(f"{_opt(param)}: {why} (got {show(value)})")


class Float(click.ParamType):
    """A finite float within ``[lo, hi]`` (either end open, either end absent)."""

    name = "number"

    def __init__(
        self,
        lo: float | None = None,
        hi: float | None = None,
        *,
        lo_open: bool = False,
        hi_open: bool = False,
        unit: str = "",
    ) -> None:
        self.lo, self.hi, self.lo_open, self.hi_open, self.unit = lo, hi, lo_open, hi_open, unit

    @property
    def limit(self) -> str:
        return interval_text(self.lo, self.hi, self.lo_open, self.hi_open, self.unit)

    def why(self, value: Any) -> tuple[float | None, str]:
        """``(value, "")`` when valid, else ``(None, why it is not)``."""
        return number_why(value, self.lo, self.hi, self.lo_open, self.hi_open, self.unit)

    def convert(
        self, value: Any, param: click.Parameter | None, ctx: click.Context | None
    ) -> float:
        x, why = self.why(value)
        if x is None:
            raise InputError(f"{_opt(param)}: {show(value)} {why}")
        return x

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        return "X"


class Int(click.ParamType):
    """An integer within ``[lo, hi]``."""

    name = "integer"

    def __init__(self, lo: int | None = None, hi: int | None = None, unit: str = "") -> None:
        self.lo, self.hi, self.unit = lo, hi, unit

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> int:
        limit = interval_text(self.lo, self.hi, False, False, self.unit)
        if isinstance(value, bool):
            raise _refuse(param, f"must be a whole number {limit}", value)
        if isinstance(value, int):
            n = value
        else:
            try:
                n = int(str(value).strip(), 10)
            except ValueError:
                raise _refuse(param, f"must be a whole number {limit}", value) from None
        if (self.lo is not None and n < self.lo) or (self.hi is not None and n > self.hi):
            raise _refuse(param, f"must be a whole number {limit}", value)
        return n

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        return "N"


class FloatList(click.ParamType):
    """A comma-separated list of 1 .. ``max_items`` numbers, each checked by ``item``.

    Returns the text unchanged (the commands parse it themselves, with their own words in
    the messages), once every item is known to be valid.
    """

    name = "list"

    def __init__(self, item: Float, max_items: int = MAX_LIST) -> None:
        self.item, self.max_items = item, max_items

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if not isinstance(value, str):
            value = ",".join(str(v) for v in value) if isinstance(value, Sequence) else str(value)
        i = self.item
        try:
            parse_numbers(
                value,
                name=_opt(param),
                lo=i.lo,
                hi=i.hi,
                lo_open=i.lo_open,
                hi_open=i.hi_open,
                unit=i.unit,
                max_items=self.max_items,
            )
        except NumbersError as exc:
            # an item at fault is named with its limit; a list as a whole is shown as given
            raise (
                InputError(str(exc))
                if exc.item is not None
                else _refuse(param, exc.why, value[:40])
            ) from None
        return value

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        return "X1,X2,..."


class Time(click.ParamType):
    """An ISO 8601 time inside what the store can hold (or one of ``words``); the text is returned unchanged."""

    name = "time"

    def __init__(self, words: Sequence[str] = ()) -> None:
        self.words = tuple(words)

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        import pandas as pd

        text = str(value).strip()
        if text in self.words:
            return text
        try:
            t = pd.Timestamp(text)
        except (ValueError, TypeError, OverflowError):
            raise _refuse(
                param,
                f"must be an ISO 8601 time such as 2020-01-31 or 2020-01-31T06:00Z, between "
                f"{TIME_MIN} and {TIME_MAX}",
                value,
            ) from None
        if t is pd.NaT or pd.isna(t):
            raise _refuse(param, "must be an ISO 8601 time, not NaT", value)
        naive = t.tz_convert("UTC").tz_localize(None) if t.tzinfo is not None else t
        if not pd.Timestamp(TIME_MIN) <= naive < pd.Timestamp(TIME_MAX):
            raise _refuse(
                param,
                f"must be a time between {TIME_MIN} and {TIME_MAX} (what the store can hold)",
                value,
            )
        return text

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        return "ISO"


class OutputFile(click.Path):
    """A file the command writes: one of ``suffixes`` (the command reports a folder it cannot write).

    An unknown suffix is refused rather than written in some default format
    (``--per-start x.docx`` is not a CSV file).
    """

    def __init__(self, suffixes: Sequence[str]) -> None:
        super().__init__(dir_okay=False, path_type=Path)
        self.suffixes = tuple(s.lower() for s in suffixes)

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        path = Path(value)
        if path.suffix.lower() not in self.suffixes:
            raise InputError(
                f"{_opt(param)}: must be a {' or '.join(self.suffixes)} file (got {str(value)!r}): "
                f"other kinds of file are refused, not written as {self.suffixes[0]}"
            )
        if path.is_dir():
            raise _refuse(param, "is a folder, not a file", str(value))
        return path
