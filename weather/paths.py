"""Path resolution that names the path when it cannot be resolved (a symlink loop, ``ELOOP``).

``Path.resolve()`` raises ``RuntimeError("Symlink loop from ...")`` on Python < 3.13 and
``OSError(ELOOP)`` on later versions; a caller that resolves a path a user gave goes through
:func:`resolved`, so either is one :class:`~wxops.weather.errors.InputError` naming the path.
"""

from __future__ import annotations

from pathlib import Path

from wxops.weather.errors import InputError

__all__ = ["resolved"]


def resolved(path: str | Path, what: str = "") -> Path:
    """``Path(path).resolve()`` (symlinks and ``..`` resolved; the path need not exist).

    Parameters
    ----------
    path : the path as given.
    what : how the message names it (``"job[0].output_dir"``); default the path itself.

    Raises
    ------
    InputError : ``WHAT: PATH is a symlink loop`` (or the OS reason) when it cannot be resolved.
    """
    p = Path(path)
    label = f"{what}: {p}" if what else str(p)
    try:
        return p.resolve()
    except RuntimeError:  # Python < 3.13: "Symlink loop from ..."
        raise InputError(
            f"{label}: cannot be resolved: a symlink loop (a link that points back to itself)"
        ) from None
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise InputError(f"{label}: cannot be resolved: {why}") from None
