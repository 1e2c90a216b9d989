"""Progress bars: live widgets in an interactive session, one finished line in stored outputs.

``make notebooks`` and ``make nbtest`` set ``REPRO_PROGRESS=plain``. A plain bar prints nothing
while it runs and one line when it closes (``station: 100%|####| 247/247 [00:12, 20.1it/s]``),
so executed notebooks carry no widget state and a static viewer shows the finished bar rather
than ``0%``. Otherwise :func:`progress` is ``tqdm.auto.tqdm``.
"""

from __future__ import annotations

import os
import sys

from tqdm import std


class FinalLineBar(std.tqdm):
    """A tqdm bar that stays silent while running and writes its final state on close."""

    def __init__(self, *args, **kwargs):
        kwargs["delay"] = float("inf")
        kwargs.setdefault("file", sys.stderr)
        kwargs.setdefault("ascii", True)
        super().__init__(*args, **kwargs)

    def close(self):
        if not getattr(self, "disable", True) and hasattr(self, "last_print_t"):
            self.fp.write(self.__str__() + "\n")
            self.fp.flush()
        super().close()


def plain() -> bool:
    """True when bars should be plain (``REPRO_PROGRESS=plain``)."""
    return os.environ.get("REPRO_PROGRESS", "").strip().lower() == "plain"


def progress(iterable=None, **kwargs):
    """``tqdm(iterable, **kwargs)``: a widget interactively, :class:`FinalLineBar` when plain."""
    if plain():
        return FinalLineBar(iterable, **kwargs)
    from tqdm.auto import tqdm

    return tqdm(iterable, **kwargs)
