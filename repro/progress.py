"""Progress bars: live widgets in an interactive session, plain lines under ``make``.

Interactively :func:`progress` is ``tqdm.auto.tqdm``: a bar from the first moment, with the
elapsed time, and an ETA from the first finished step on.

``make notebooks``, ``make nbtest`` and ``make robustness`` set ``REPRO_PROGRESS=plain``. A
plain bar (:class:`PlainBar`) prints

* every ``REPRO_PROGRESS_EVERY`` seconds (default 10) one status line, ``krose risk: 3/10
  done, 00:42 elapsed, ETA 01:38`` (``ETA ?`` until the first step is done), to the terminal
  the command runs in: inside a Jupyter kernel that is the kernel's own stderr, not the
  notebook, so an executed notebook carries no timings;
* when it closes, one finished line (``station: 100%|####| 247/247 [00:12, 20.1it/s]``) to
  its file (the notebook's stderr), so a static viewer shows the finished bar, not ``0%``.
"""

from __future__ import annotations

import os
import sys
import threading
import time

from tqdm import std

#: seconds between the status lines of a plain bar (``$REPRO_PROGRESS_EVERY`` overrides)
EVERY = 10.0


def _every() -> float:
    raw = os.environ.get("REPRO_PROGRESS_EVERY", "").strip()
    try:
        x = float(raw) if raw else EVERY
    except ValueError:
        return EVERY
    return x if 0.1 <= x <= 3600 else EVERY


class _Terminal:
    """Where status lines go: the terminal behind a Jupyter kernel, else ``sys.stderr``."""

    def __init__(self):
        fd = getattr(sys.stderr, "_original_stdstream_copy", None)  # ipykernel's copy of fd 2
        self.fd = fd if isinstance(fd, int) else None

    def write(self, text: str) -> None:
        try:
            if self.fd is not None:
                os.write(self.fd, text.encode("utf-8", "replace"))
            else:
                sys.stderr.write(text)
                sys.stderr.flush()
        except (OSError, ValueError):  # a closed terminal: progress is never an error
            pass


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    h, rest = divmod(s, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60:02d}:{rest % 60:02d}"


class PlainBar(std.tqdm):
    """A tqdm bar for logs: status lines every few seconds to the terminal, one finished line
    to its file when it closes, nothing else.

    ``status_file`` (a writable text stream) replaces the terminal for the status lines;
    ``every`` the seconds between them."""

    def __init__(self, *args, status_file=None, every: float | None = None, **kwargs):
        kwargs["delay"] = float("inf")
        kwargs.setdefault("file", sys.stderr)
        kwargs.setdefault("ascii", True)
        self._status = status_file if status_file is not None else _Terminal()
        self._every = _every() if every is None else float(every)
        self._stop = threading.Event()
        super().__init__(*args, **kwargs)
        if not self.disable:
            self._thread = threading.Thread(target=self._tick, name="repro-progress",
                                            daemon=True)
            self._thread.start()

    def status_line(self) -> str:
        """``desc: n/total done, elapsed, ETA`` (``ETA ?`` before the first step is done)."""
        elapsed = time.time() - self.start_t
        n, total = self.n, self.total
        head = f"{self.desc}: " if self.desc else ""
        done = f"{n}/{total}" if total else f"{n}"
        if total and n >= total:
            eta = "ETA 00:00"
        elif total and n > 0:
            eta = f"ETA {_clock(elapsed / n * (total - n))}"
        else:
            eta = "ETA ?"
        return f"{head}{done} done, {_clock(elapsed)} elapsed, {eta}"

    def _tick(self) -> None:
        while not self._stop.wait(self._every):
            self._status.write(self.status_line() + "\n")

    def close(self):
        self._stop.set()
        if not getattr(self, "disable", True) and hasattr(self, "last_print_t"):
            self.fp.write(self.__str__() + "\n")
            self.fp.flush()
        super().close()


#: the name this class had when it only wrote the finished line
FinalLineBar = PlainBar


def plain() -> bool:
    """True when bars should be plain (``REPRO_PROGRESS=plain``)."""
    return os.environ.get("REPRO_PROGRESS", "").strip().lower() == "plain"


def progress(iterable=None, **kwargs):
    """``tqdm(iterable, **kwargs)``: a widget interactively, :class:`PlainBar` when plain."""
    if plain():
        return PlainBar(iterable, **kwargs)
    from tqdm.auto import tqdm

    return tqdm(iterable, **kwargs)
