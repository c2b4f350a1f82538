"""Read a TOML configuration file (networks, operations, limit tables, objects, services, reports)."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from wxops.weather.errors import ConfigError

__all__ = ["read_toml", "read_text"]


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """Parse ``path`` as TOML; :class:`ConfigError` naming the file and ``what`` it should be otherwise.

    Parameters
    ----------
    path : the file.
    what : what the file is, for the message (``"network file"``, ``"service config"``).
    """
    path = Path(path)
    text = read_text(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({what}): {exc}") from None


def read_text(path: str | Path, what: str, encoding: str = "utf-8") -> str:
    """The text of a configuration file; one :class:`ConfigError` naming the file if it is not UTF-8.

    A file saved as Latin-1 or UTF-16 (Excel's "Unicode text") would otherwise raise a bare
    ``UnicodeDecodeError``; the message names the file and the first bad byte, never the content.
    ``encoding`` may be ``"utf-8-sig"`` to accept a byte-order mark (CSV from Excel).
    """
    path = Path(path)
    try:
        # a FIFO or a device would block the read, or never end (network check on a FIFO hung):
        # only a regular file (through symlinks) is a configuration file
        if path.exists() and not path.is_file():
            raise ConfigError(
                f"{path}: cannot read the {what}: not a regular file (a folder, FIFO or device)"
            )
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError as exc:
        if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
            why = "it is UTF-16 text"
        else:
            why = f"byte 0x{raw[exc.start]:02x} at offset {exc.start} is not UTF-8"
        raise ConfigError(
            f"{path}: cannot read the {what}: {why}; save the file as UTF-8"
        ) from None
