"""Read a TOML configuration file (networks, operations, limit tables, objects, services, reports)."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from wxops.weather.errors import ConfigError

__all__ = ["read_toml"]


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """Parse ``path`` as TOML; :class:`ConfigError` naming the file and ``what`` it should be otherwise.

    Parameters
    ----------
    path : the file.
    what : what the file is, for the message (``"network file"``, ``"service config"``).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({what}): {exc}") from None
