"""Plain progress bars write one finished line and nothing while running."""

import io

from repro.progress import FinalLineBar, progress


def test_plain_bar_writes_only_the_final_state():
    buf = io.StringIO()
    for _ in FinalLineBar(range(7), desc="work", file=buf):
        assert buf.getvalue() == ""
    out = buf.getvalue()
    assert out.count("\n") == 1 and "work" in out and "7/7" in out and "100%" in out


def test_manual_updates_and_env(monkeypatch):
    monkeypatch.setenv("REPRO_PROGRESS", "plain")
    buf = io.StringIO()
    bar = progress(total=4, desc="trials", file=buf)
    assert isinstance(bar, FinalLineBar)
    bar.update(3)
    bar.close()
    assert "3/4" in buf.getvalue()
    monkeypatch.setenv("REPRO_PROGRESS", "")
    assert not isinstance(progress(range(2), disable=True), FinalLineBar)
