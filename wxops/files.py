"""Every file the CLI and the service write goes through here: atomically, naming the file on error.

:func:`write_file` (text or bytes) and :func:`write_with` (a writer that takes a path, such as
``DataFrame.to_parquet`` or ``Dataset.to_netcdf``) write into a temporary file in the target's
own folder, ``fsync`` it, then ``os.replace`` it over the target, so the target is either the
previous file, whole, or the new one, whole: a full disk, a killed process or any OS error never
leaves a 0-byte or half-written file. The temporary file is created exclusively with a random
name and without following a symlink (``O_CREAT | O_EXCL | O_NOFOLLOW``, relative to the folder
opened once with ``O_DIRECTORY | O_NOFOLLOW``), so a hostile folder cannot make it write
elsewhere; it is removed on failure. An OS error becomes one
:class:`~wxops.weather.errors.InputError` naming the target:
``out/report.html: cannot write: no space left on device (disk full); the previous file is
unchanged``.
"""

from __future__ import annotations

import errno
import os
import secrets
from collections.abc import Callable
from pathlib import Path

from wxops.weather.errors import InputError

__all__ = ["write_file", "write_with", "cannot_write"]


def cannot_write(target: Path, exc: OSError) -> InputError:
    """The one message of a failed write: the target, the reason, and what is left."""
    why = exc.strerror or type(exc).__name__
    if exc.errno == errno.ENOSPC:
        why = "no space left on device (disk full)"
    elif exc.errno == errno.ELOOP:
        why = "a symlink loop in its folder"
    left = "the previous file is unchanged" if target.exists() else "nothing was written"
    return InputError(f"{target}: cannot write: {why}; {left}")


def _open_folder(target: Path) -> int:
    try:
        return os.open(target.parent, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW)
    except FileNotFoundError:
        raise InputError(f"{target}: cannot write: folder {target.parent} does not exist") from None
    except OSError as exc:
        raise cannot_write(target, exc) from None


def _temporary(dfd: int, target: Path) -> tuple[str, int]:
    for _ in range(100):
        tmp = f".{target.name}.{secrets.token_hex(8)}.tmp"
        try:
            fd = os.open(
                tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o666, dir_fd=dfd
            )
            return tmp, fd
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "cannot create a temporary file", str(target.parent))


def write_file(target: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``target`` atomically; returns the target.

    Raises
    ------
    InputError : naming ``target`` (the folder is missing, the disk is full, ...); the previous
        file, if any, is unchanged and no temporary file is left.
    """
    target = Path(target)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    dfd = _open_folder(target)
    tmp = None
    try:
        tmp, fd = _temporary(dfd, target)
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target.name, src_dir_fd=dfd, dst_dir_fd=dfd)
        tmp = None
        _sync_folder(dfd)
    except OSError as exc:
        raise cannot_write(target, exc) from None
    finally:
        _cleanup(dfd, tmp)
        os.close(dfd)
    return target


def write_with(target: str | Path, write: Callable[[Path], object]) -> Path:
    """``write(tmp_path)`` into a temporary file beside ``target``, then renamed over it.

    For writers that take a path (``to_parquet``, ``to_netcdf``, an Excel writer). The writer
    may replace the (empty, exclusively created) temporary file; it is fsynced before the rename.
    """
    target = Path(target)
    dfd = _open_folder(target)
    tmp = None
    try:
        tmp, fd = _temporary(dfd, target)
        os.close(fd)
        tmp_path = target.parent / tmp
        try:
            write(tmp_path)
        except RuntimeError as exc:
            # netCDF4 reports its C library's failed writes (a full disk, a file over the size
            # limit) as RuntimeError("NetCDF: HDF error"): the target is named all the same
            if "NetCDF" not in str(exc) and "HDF" not in str(exc):
                raise
            left = "the previous file is unchanged" if target.exists() else "nothing was written"
            raise InputError(
                f"{target}: cannot write: the NetCDF library failed while writing (a full disk "
                f"or a file size limit?); {left}"
            ) from None
        fd = os.open(tmp, os.O_RDONLY | os.O_NOFOLLOW, dir_fd=dfd)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target.name, src_dir_fd=dfd, dst_dir_fd=dfd)
        tmp = None
        _sync_folder(dfd)
    except OSError as exc:
        raise cannot_write(target, exc) from None
    finally:
        _cleanup(dfd, tmp)
        os.close(dfd)
    return target


def _sync_folder(dfd: int) -> None:
    try:
        os.fsync(dfd)  # the rename itself reaches the disk
    except OSError:
        pass  # some file systems cannot sync a folder; the file itself is synced


def _cleanup(dfd: int, tmp: str | None) -> None:
    if tmp is None:
        return
    try:
        os.unlink(tmp, dir_fd=dfd)
    except OSError:
        pass
