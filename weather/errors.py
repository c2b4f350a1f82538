"""Exception and warning hierarchy shared by every wxops package.

The CLI turns any :class:`WxopsError` into one ``error: ...`` line and exit
status 1; anything else is a bug and may show a traceback.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "show",
    "header_summary",
    "size_of",
    "WxopsError",
    "InputError",
    "DataError",
    "ConfigError",
    "StoreError",
    "StoreLockedError",
    "ConflictError",
    "WxopsWarning",
    "RecordLengthWarning",
]


def show(value: Any, limit: int = 40) -> str:
    """A short, printable rendering of a user value for an error message (never a file's content)."""
    text = repr(value)
    text = "".join(ch if ch.isprintable() else "?" for ch in text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def header_summary(names: Any) -> str:
    """How a message describes the columns of a file it does not recognise: how many, never which.

    The names of such a file are its first line (``/etc/shadow`` read as a table has one column,
    ``root:*:...``): a message says what was expected and how many columns were found.
    """
    n = len(names)
    return f"the header has {n} column{'s' if n != 1 else ''}"


def size_of(value: Any) -> str:
    """A file's value described by its length (``3 characters``), never shown."""
    n = len(str(value))
    return f"{n} character{'s' if n != 1 else ''}"


class WxopsError(Exception):
    """Base of every error wxops raises on purpose (bad input, bad data, bad config)."""


class InputError(WxopsError):
    """A file or argument cannot be read: names the file, line/record and field."""


class DataError(WxopsError):
    """The data exist but cannot support the request (no variable, no events, empty period)."""


class ConfigError(WxopsError):
    """A configuration, network, operation or table file is invalid."""


class StoreError(WxopsError):
    """The DuckDB store cannot be opened or is inconsistent."""


class StoreLockedError(StoreError):
    """Another process holds the store's write lock longer than we are willing to wait."""


class ConflictError(StoreError):
    """An ingest would overwrite existing, different values for the same time."""


class WxopsWarning(UserWarning):
    """Base of wxops' own warnings (the tests turn them into errors)."""


class RecordLengthWarning(WxopsWarning):
    """The record is shorter than docs/methods.md 3 asks for (20 years; loudly below 5)."""
