"""The one rule for every command's output paths: checked before any work starts.

Each command names its outputs (``--out DIR``, ``--out FILE``, ``--json PATH``, ...) and calls
:func:`require_writable` on each before it loads a model, runs a step or creates a directory. A
path that cannot be written is one :class:`~sapomdp.errors.UserError` line naming the path and
the reason (not a directory, permission denied, read-only file system, cannot create entries
there), which the CLI prints with exit status 2. Nothing is created by the check: it probes the
nearest existing directory with a uniquely named entry that it removes at once.
"""

from __future__ import annotations

import errno
import os
import tempfile
from enum import Enum
from pathlib import Path

from sapomdp.errors import UserError


class OutputKind(Enum):
    """What the command will write at the path."""

    #: a directory, created (with its parents) if missing, that files are written into
    DIRECTORY = "directory"
    #: a file, written or replaced; its missing parent directories are created
    FILE = "file"


_REASONS = {
    errno.EROFS: "read-only file system",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.ENOENT: "no entries can be created there",
    errno.ENOTDIR: "not a directory",
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "disk quota exceeded",
}


def _reason(exc: OSError) -> str:
    if exc.errno in _REASONS:
        return _REASONS[exc.errno]
    return exc.strerror or type(exc).__name__


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists (``lexists``: a dangling link counts)."""
    for candidate in (path, *path.parents):
        if os.path.lexists(candidate):
            return candidate
    return Path(path.anchor or ".")


def _probe_directory(option: str, path: Path, directory: Path) -> None:
    """Create and remove one uniquely named entry in ``directory``: the kernel's answer to
    "can I create ``path`` here", for permissions, read-only mounts and pseudo file systems."""
    try:
        probe = tempfile.mkdtemp(prefix=".sapomdp-write-check-", dir=directory)
    except OSError as exc:
        reason = _reason(exc)
        raise UserError(f"{option} {path}: cannot create it in {directory}: {reason}") from None
    os.rmdir(probe)


def require_writable(option: str, path: Path, kind: OutputKind) -> None:
    """Raise a one-line :class:`UserError` unless the command can write ``path``.

    Args:
        option: the command-line option that gave ``path`` (``--out``, ``--json``, ...), for
            the message.
        path: the output path, relative to the working directory or absolute.
        kind: a directory to create and fill, or a file to write.

    Raises:
        UserError: an existing path of the other kind, an ancestor that is a file, a directory
            where entries cannot be created (permissions, read-only file system, ``/proc``,
            ``/sys``), or an existing file that cannot be opened for writing.
    """
    absolute = Path(os.path.abspath(path))
    existing = _nearest_existing(absolute)
    if existing == absolute:
        if kind is OutputKind.DIRECTORY:
            if not absolute.is_dir():
                raise UserError(f"{option} {path}: exists and is not a directory")
            _probe_directory(option, path, absolute)
            return
        if absolute.is_dir():
            raise UserError(f"{option} {path}: is a directory; give a file path")
        try:
            with absolute.open("ab"):
                pass
        except OSError as exc:
            raise UserError(f"{option} {path}: cannot write it: {_reason(exc)}") from None
        return
    if not existing.is_dir():
        raise UserError(f"{option} {path}: {existing} is not a directory")
    _probe_directory(option, path, existing)
