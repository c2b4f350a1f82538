"""The Python API for notebooks and scripts: ``wxops.open(db)`` and result objects.

::

    import wxops
    study = wxops.open("wxops.duckdb")          # a store made by `wxops ingest` / `wxops demo`
    site = study.site("nora10")
    res = site.windows(hs=[1.5, 2.0], durations_h=[12, 24], by="month")
    res.table                                     # tidy DataFrame, as `wxops windows --format csv`
    res.plot.heatmap()                            # the report's figure (matplotlib Figure)

Every analysis returns a :class:`Result`: ``.table`` (the tidy table the CLI prints and the
report renders, one row per criterion x period x ...), ``.data`` (what it was computed from:
the series, or the per-start frame of a simulation), ``.fits`` where distributions were fitted
(scipy frozen distributions), a one-screen ``repr`` and ``_repr_html_`` for Jupyter, and
``.plot.<kind>()`` built on the report's own figure functions.

The store is opened read-only unless something is written (:meth:`Study.ingest`), so a notebook
never blocks the nightly job for longer than one query.

This package opens a store (:func:`open`, :class:`Study`); :class:`Site` lives in
:mod:`wxops.api.site`, :class:`Result` in :mod:`wxops.api.result`, the plots in
:mod:`wxops.api.plots`; all are importable from here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wxops.api.result import Result
from wxops.api.site import Site

__all__ = ["open", "Study", "Site", "Result"]


def open(db: str | Path) -> Study:
    """Open a wxops store (a DuckDB file) for analysis.

    Parameters
    ----------
    db : path of the store (``wxops.duckdb``); it must exist (use :meth:`Study.create` for a new one).
    """
    return Study(Path(db))


@dataclass
class Study:
    """A store and the sites in it."""

    path: Path

    @classmethod
    def create(cls, db: str | Path) -> Study:
        """A new (or existing) store at ``db``, created with its schema."""
        from wxops.weather.store import Store

        Store(db).close()
        return cls(Path(db))

    def _store(self, write: bool = False):
        from wxops.weather.store import Store

        return Store(self.path, read_only=not write)

    def sites(self) -> Any:
        """The sites as a DataFrame (name, lat, lon, datasets, span), as ``wxops sites``."""
        import pandas as pd

        store = self._store()
        try:
            return pd.DataFrame(store.sites())
        finally:
            store.close()

    def site(self, name: str) -> Site:
        """One site; analyses on it read its series once and reuse it."""
        return Site(self, name)

    def ingest(self, files: Sequence[str | Path], *, site: str, **options: Any) -> Any:
        """Ingest files into the store (as ``wxops ingest``); returns the ingest summary."""
        from wxops.weather.ingest import ingest_files

        store = self._store(write=True)
        try:
            return ingest_files(store, [Path(f) for f in files], site=site, **options)
        finally:
            store.close()

    def __repr__(self) -> str:
        return f"<wxops.Study {self.path}>"
