"""Plain progress bars: status lines every few seconds to the terminal (never into the
notebook), one finished line to their file; interactive bars are tqdm's."""

import io
import time

from repro.progress import PlainBar, _Terminal, progress


def test_plain_bar_writes_only_the_final_state_to_its_file():
    buf, status = io.StringIO(), io.StringIO()
    for _ in PlainBar(range(7), desc="work", file=buf, status_file=status, every=3600):
        assert buf.getvalue() == ""
    out = buf.getvalue()
    assert out.count("\n") == 1 and "work" in out and "7/7" in out and "100%" in out


def test_plain_bar_says_done_total_and_eta_every_few_seconds():
    buf, status = io.StringIO(), io.StringIO()
    bar = PlainBar(total=4, desc="trials", file=buf, status_file=status, every=0.05)
    deadline = time.monotonic() + 20
    while "ETA ?" not in status.getvalue() and time.monotonic() < deadline:
        time.sleep(0.02)  # before the first step: elapsed, no ETA yet
    first = status.getvalue().splitlines()[0]
    assert first.startswith("trials: 0/4 done, 00:0") and first.endswith("elapsed, ETA ?")
    bar.update(1)
    while "1/4 done" not in status.getvalue() and time.monotonic() < deadline:
        time.sleep(0.02)
    line = [x for x in status.getvalue().splitlines() if "1/4" in x][0]
    assert "elapsed, ETA 00:" in line  # an estimate from the first finished step
    bar.update(3)
    bar.close()
    assert buf.getvalue().count("\n") == 1 and "4/4" in buf.getvalue()
    n = len(status.getvalue().splitlines())
    time.sleep(0.2)
    assert len(status.getvalue().splitlines()) == n  # no line after it closed


def test_status_line_text():
    bar = PlainBar(total=10, desc="risk", file=io.StringIO(), status_file=io.StringIO(),
                   every=3600)
    bar.start_t -= 42
    bar.update(3)
    assert bar.status_line() == "risk: 3/10 done, 00:42 elapsed, ETA 01:38"
    bar.close()


def test_manual_updates_and_env(monkeypatch):
    monkeypatch.setenv("REPRO_PROGRESS", "plain")
    buf = io.StringIO()
    bar = progress(total=4, desc="trials", file=buf, status_file=io.StringIO())
    assert isinstance(bar, PlainBar)
    bar.update(3)
    bar.close()
    assert "3/4" in buf.getvalue()
    monkeypatch.setenv("REPRO_PROGRESS", "")
    assert not isinstance(progress(range(2), disable=True), PlainBar)


def test_outside_a_kernel_status_lines_go_to_stderr(capsys):
    _Terminal().write("hello\n")
    assert capsys.readouterr().err == "hello\n"


def test_inside_a_kernel_status_lines_go_to_the_terminal_not_the_notebook(monkeypatch):
    import os

    r, w = os.pipe()

    class KernelStderr(io.StringIO):  # ipykernel's stream keeps a copy of the real fd 2
        _original_stdstream_copy = w

    notebook = KernelStderr()
    monkeypatch.setattr("sys.stderr", notebook)
    _Terminal().write("status\n")
    os.close(w)
    assert os.read(r, 100) == b"status\n" and notebook.getvalue() == ""
    os.close(r)
