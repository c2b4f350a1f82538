"""Shared CLI state: where the store is, opened lazily once per command."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:  # the store pulls in duckdb and pandas: loaded when a command opens it
    from wxops.weather.store import Store

__all__ = ["AppContext", "pass_app", "default_db_path", "AliasOption"]


def default_db_path() -> Path:
    """``$WXOPS_DB`` when set, else ``./wxops.duckdb``."""
    return Path(os.environ.get("WXOPS_DB") or "wxops.duckdb")


@dataclass
class AppContext:
    """What every command needs: the store path, and the open store once asked for."""

    db_path: Path
    _store: Store | None = field(default=None, repr=False)

    def store(self, *, read_only: bool = False) -> Store:
        """Open the store (created on first use unless ``read_only``)."""
        if self._store is None:
            from wxops.weather.store import Store

            self._store = Store(self.db_path, read_only=read_only)
        return self._store

    def close(self) -> None:
        if self._store is not None:
            self._store.close()
            self._store = None


pass_app = click.make_pass_decorator(AppContext)


class AliasOption(click.Option):
    """An option whose later names are hidden aliases: ``--max-gap-h`` shown, ``--max-gap`` still accepted."""

    def get_help_record(self, ctx: click.Context):
        shown, self.opts = self.opts, self.opts[:1]
        try:
            return super().get_help_record(ctx)
        finally:
            self.opts = shown
