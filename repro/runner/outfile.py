"""The ``out`` file of a sweep on disk: checked before any trial runs, locked, written atomically.

:func:`check_out` runs before the first trial: the path must be (or become) a regular file
whose directory can hold it, its lock file and its temporary file; a directory, a FIFO, a
device or a symlink to one of them, a parent that is a file, a name too long for the file
system, a dangling symlink or a directory where the lock file goes are one
:class:`ResultsFileError` line naming the path. A symlink to a regular file is followed (the
target is rewritten, the link kept). :func:`locked` holds the lock (``.<name>.lock`` beside
the file) and :func:`write_atomic` writes through ``.<name>.tmp<pid>`` and a rename; a write
that fails (no space left, a file size limit, a read-only file system) is one line naming the
file, and the temporary file is removed on every path out, including an interrupt.
"""

from __future__ import annotations

import errno
import io
import os
import stat
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pandas as pd

_WHY = {errno.ENOSPC: "no space left on the device", errno.EDQUOT: "disk quota exceeded",
        errno.EFBIG: "file too large (a file system or process file-size limit)",
        errno.EROFS: "read-only file system", errno.EACCES: "permission denied",
        errno.EPERM: "operation not permitted", errno.ENAMETOOLONG: "name too long",
        errno.ENOTDIR: "a parent is not a directory", errno.EISDIR: "is a directory",
        errno.ELOOP: "a symlink where a file should be", errno.ENOENT: "no such directory"}


class ResultsFileError(ValueError):
    """A results file that cannot be read or written as one (one line, naming the file)."""


class ResultsLockedError(RuntimeError):
    """Another sweep held the lock on a results file for longer than the timeout."""


def why(exc: OSError) -> str:
    """A short reason for an OSError (no path: the caller names the file)."""
    return _WHY.get(exc.errno, " ".join(str(exc.strerror or exc).split()))


def lock_path(path: str | Path) -> Path:
    path = Path(path)
    return path.with_name(f".{path.name}.lock")


def tmp_path(path: str | Path) -> Path:
    path = Path(path)
    return path.with_name(f".{path.name}.tmp{os.getpid()}")


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _name_max(directory: Path) -> int:
    d = directory
    while not os.path.isdir(d) and d != d.parent:
        d = d.parent
    try:
        return os.pathconf(d, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _name_fits(path: Path, bad) -> None:
    limit = _name_max(path.parent)
    for name, what in ((path.name, "its name"), (lock_path(path).name, "its lock file"),
                       (tmp_path(path).name, "its temporary file")):
        if len(os.fsencode(name)) > limit:
            raise bad(f"name too long: {what} {name[:40]}... needs {len(os.fsencode(name))} "
                      f"bytes, the file system allows {limit}")


def check_out(out: str | Path) -> Path:
    """The file to write for ``out`` (a symlink to a regular file is followed), checked.

    Raises
    ------
    ResultsFileError
        one line naming ``out``: it is (or links to) a directory, FIFO, socket or device, a
        dangling symlink, a path under a file, a name too long for its file system (with the
        lock and temporary names it needs), or the lock file's place is taken by something
        that is not a regular file.
    """
    given = Path(out)

    def bad(msg: str) -> ResultsFileError:
        return ResultsFileError(f"{given}: {msg}")

    path = given
    _name_fits(path, bad)
    try:
        link = path.is_symlink()
    except OSError as exc:
        raise bad(f"cannot use it as a results file ({why(exc)})") from None
    if link:
        target = Path(os.path.realpath(path))
        if not target.exists():
            raise bad(f"is a symlink to {target}, which does not exist")
        path = target
        _name_fits(path, bad)
    try:
        st = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):  # a parent that is a file: named below
        st = None
    except OSError as exc:
        raise bad(f"cannot use it as a results file ({why(exc)})") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        what = _kind(st.st_mode)
        raise bad(f"is {what}, not a results file" if given == path else
                  f"is a symlink to {path}, which is {what}, not a results file")
    anc = path.parent
    while not os.path.lexists(anc) and anc != anc.parent:
        anc = anc.parent
    if os.path.islink(anc) and not os.path.exists(anc):
        raise bad(f"its directory {anc} is a dangling symlink")
    if not anc.is_dir():
        raise bad(f"{anc} is a file, not a directory, so the results file cannot go under it")
    lock = lock_path(path)
    try:
        lst = os.lstat(lock)
    except FileNotFoundError:
        lst = None
    except OSError as exc:
        raise bad(f"cannot use its lock file {lock} ({why(exc)})") from None
    if lst is not None and not stat.S_ISREG(lst.st_mode):
        raise bad(f"where its lock file {lock} goes there is {_kind(lst.st_mode)}"
                  if not stat.S_ISLNK(lst.st_mode) else f"its lock file {lock} is a symlink")
    return path


def _mkdir(path: Path) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ResultsFileError(f"{path}: cannot create its directory {path.parent} "
                               f"({why(exc)})") from None


@contextmanager
def locked(path: str | Path, timeout: float, announce: bool = True) -> Iterator[None]:
    """Hold an exclusive ``fcntl.flock`` on ``.<name>.lock`` beside ``path``.

    If another process holds it, wait up to ``timeout`` seconds (saying so once on stderr when
    ``announce``), then raise :class:`ResultsLockedError` naming the file and the holder's pid.
    A lock file that cannot be created (a read-only directory, a full disk) or is not a
    regular file is one :class:`ResultsFileError` line.
    """
    import fcntl

    path = Path(path)
    _mkdir(path)
    lock = lock_path(path)
    flags = os.O_RDWR | os.O_CREAT | os.O_NONBLOCK | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(lock, flags, 0o644)
    except OSError as exc:
        raise ResultsFileError(f"{path}: cannot create its lock file {lock.name} "
                               f"({why(exc)})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ResultsFileError(f"{path}: its lock file {lock.name} is not a regular file")
        deadline = time.monotonic() + timeout
        told = False
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
                if time.monotonic() >= deadline:
                    raise ResultsLockedError(
                        f"{path}: another sweep (pid {holder}) is writing this file; gave up "
                        f"after waiting {timeout:g} s (lock_timeout)") from None
                if announce and not told:
                    print(f"{path}: waiting for the sweep of pid {holder} to finish "
                          f"(up to {timeout:g} s)", file=sys.stderr)
                    told = True
                time.sleep(min(0.1, max(deadline - time.monotonic(), 0.0)))
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as exc:
            raise ResultsFileError(f"{path}: cannot write its lock file {lock.name} "
                                   f"({why(exc)})") from None
        yield
    finally:
        os.close(fd)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def write_atomic(path: str | Path, data: bytes, what: str = "file") -> None:
    """Write ``data`` to ``path`` through ``.<name>.tmp<pid>``, fsync and a rename.

    On any failure (an OSError is one :class:`ResultsFileError` line naming ``path``, an
    interrupt is re-raised) the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    _mkdir(path)
    tmp = tmp_path(path)
    done = False
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW
                     | getattr(os, "O_CLOEXEC", 0), 0o644)
        try:
            _write_all(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
        done = True
    except OSError as exc:
        raise ResultsFileError(f"{path}: cannot write the {what} ({why(exc)}); the file is left "
                               "as it was") from None
    finally:
        if not done:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def write_csv_atomic(df: pd.DataFrame, path: str | Path) -> None:
    """Write a plain CSV of ``df`` through a temporary file and a rename (never half-written).

    For tables other than sweep results; sweeps use :class:`repro.runner.store.ResultsStore`.
    """
    buf = io.StringIO()
    df.to_csv(buf, index=False)
    write_atomic(path, buf.getvalue().encode("utf-8"), "CSV file")
