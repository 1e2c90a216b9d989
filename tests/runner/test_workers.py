"""Worker processes die with the sweep that started them, even when it is SIGKILLed."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import psutil
import pytest

SCRIPT = textwrap.dedent("""
    import os, sys, time
    from repro.runner import run_trials

    def sleepy(config, seed):
        open(os.path.join(config, f"{os.getpid()}.pid"), "w").close()
        time.sleep(120)
        return {"v": 1}

    if __name__ == "__main__":
        run_trials(sleepy, sys.argv[1], 4, workers=2, scheduler=sys.argv[2], progress=False)
""")


def _alive(pids):
    alive = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                alive.append(pid)
        except psutil.NoSuchProcess:
            pass
    return alive


@pytest.mark.parametrize("scheduler", ["processes", "local"])
def test_sigkill_of_the_parent_leaves_no_worker(tmp_path, scheduler):
    script = tmp_path / "sweep.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "REPRO_SCHEDULER": ""}
    parent = subprocess.Popen([sys.executable, str(script), str(tmp_path), scheduler], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("*.pid"))) < 2:  # two trials are running
            assert parent.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        workers = {int(p.stem) for p in tmp_path.glob("*.pid")}
        family = {c.pid for c in psutil.Process(parent.pid).children(recursive=True)}
        assert workers <= family
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.monotonic() + 15
        while _alive(family) and time.monotonic() < deadline:
            time.sleep(0.05)
        left = _alive(family)
    finally:
        if parent.poll() is None:
            parent.kill()
    for pid in left:  # clean up before failing
        os.kill(pid, signal.SIGKILL)
    assert left == [], f"processes outlived their parent: {left}"
