"""What every section reads: store, site, series, summary and the figure caption."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from types import TracebackType
from typing import Any

import pandas as pd

from wxops.weather.errors import WxopsWarning

__all__ = ["SectionContext", "captured_warnings"]


@dataclass
class SectionContext:
    """Inputs shared by the sections of one report.

    Attributes
    ----------
    store : the :class:`weather.Store` (sections that need forecasts read it).
    site : site name.
    series : ``store.series(site, ...)``: regular UTC index, canonical columns, NaN missing.
    info : :func:`wxops.weather.info.site_info` of the same dataset.
    caption : "site, dataset, span, step" line that every figure carries.
    base_dir : folder of the report config (relative paths in section options).
    """

    store: Any
    site: str
    series: pd.DataFrame
    info: dict[str, Any]
    caption: str
    base_dir: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def variables(self) -> set[str]:
        return {c for c in self.series.columns if self.series[c].notna().any()}


class captured_warnings:
    """Context manager collecting wxops warnings (e.g. record-length) as text for the section."""

    def __init__(self) -> None:
        self.messages: list[str] = []

    def __enter__(self) -> captured_warnings:
        self._cm = warnings.catch_warnings(record=True)
        self._log = self._cm.__enter__()
        warnings.simplefilter("always", WxopsWarning)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._cm.__exit__(exc_type, exc, tb)
        for w in self._log:
            if issubclass(w.category, WxopsWarning):
                msg = str(w.message)
                if msg not in self.messages:
                    self.messages.append(msg)
            else:  # not ours: pass it on unchanged
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
