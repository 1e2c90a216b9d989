import os
import shutil
import signal
import subprocess
from contextlib import contextmanager
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = Path(__file__).resolve().parent.parent

#: set by ``make checks`` for the notebooks that share the pytest session; a unit test sees
#: the environment of ``make unit``, where they are unset
NOTEBOOK_ONLY_ENV = ("REPRO_OUTPUT_DIR", "REPRO_PROGRESS", "REPRO_ANIMATION_FRAMES",
                     "REPRO_FIGURE_FILES")


@pytest.fixture(autouse=True)
def _unit_test_environment(monkeypatch):
    """Every test under tests/ runs without the notebooks' variables (restored afterwards,
    so a notebook that the same worker runs next still has them)."""
    for name in NOTEBOOK_ONLY_ENV:
        monkeypatch.delenv(name, raising=False)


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


@contextmanager
def _no_hang(seconds: float):
    def boom(*_):
        raise TimeoutError(f"still running after {seconds} s: a hang")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(int(seconds))
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@pytest.fixture
def sigint_raises():
    """Ctrl-C raises KeyboardInterrupt in this test, as in a terminal, also when the test run
    itself was started with SIGINT ignored (``nohup``, ``cmd &`` in a script: Python then
    leaves SIGINT ignored and a Ctrl-C test could never see its interrupt)."""
    import signal

    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


@pytest.fixture
def no_hang():
    """``with no_hang(seconds):`` fails with TimeoutError instead of waiting forever (a hang
    guard for hostile inputs: a FIFO that blocks, an exponent that never ends)."""
    return _no_hang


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
