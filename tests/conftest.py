import os
import shutil
import subprocess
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


def copy_repository(dest: Path) -> Path:
    """The work tree's tracked and new files (not .venv, build/ or ignored files) in ``dest``;
    commands run there (with this checkout's .venv) import the copy's ``repro``."""
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
                           cwd=ROOT, capture_output=True, check=True).stdout.decode().split("\0")
    for f in filter(None, files):
        if (ROOT / f).is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, dest / f)
    return dest


@pytest.fixture
def repo_copy(tmp_path):
    """A copy of the repository (:func:`copy_repository`) under ``tmp_path / "repo"``."""
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("needs a git checkout")
    return copy_repository(tmp_path / "repo")
