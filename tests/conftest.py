import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def worlds_dir() -> Path:
    return ROOT / "data" / "worlds"


@pytest.fixture
def refuses():
    """``refuses(call, exc, match)``: ``call()`` raises ``exc`` with a one-line message
    matching ``match`` (the argument's name)."""

    def check(call, exc, match):
        with pytest.raises(exc, match=match) as info:
            call()
        msg = str(info.value)
        assert msg.strip() and "\n" not in msg, f"not one line: {msg!r}"
        e = info.value
        assert e.__suppress_context__ or (e.__cause__ is None and e.__context__ is None), (
            "the traceback would show a second, chained error")

    return check
