"""The README's "Running on a cluster": a scheduler and a worker started from the command line
(``dask scheduler``, ``dask worker``, on loopback), a sweep sent to it with
``REPRO_SCHEDULER``, and the same rows as a serial run."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from repro.paths import ROOT
from repro.runner import read_results

DASK = Path(sys.executable).parent / "dask"


def _start(args, log):
    return subprocess.Popen([str(DASK), *args], stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True, cwd=ROOT)


def _stop(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)  # its own session: the worker's nanny child too
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=20)


@pytest.fixture
def cluster(tmp_path):
    if not DASK.exists():
        pytest.skip("the dask command is not installed in this environment")
    info = tmp_path / "scheduler.json"
    log = open(tmp_path / "cluster.log", "w")
    procs = [_start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(info)], log)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert info.exists(), (tmp_path / "cluster.log").read_text()
        address = json.loads(info.read_text())["address"]
        procs.append(_start(["worker", "--scheduler-file", str(info), "--nworkers", "1",
                             "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"], log))
        yield address
    finally:
        for p in reversed(procs):
            _stop(p)
        log.close()


def _repro(*args, env):
    return subprocess.run([sys.executable, "-m", "repro", *args], capture_output=True,
                          text=True, env={**os.environ, **env}, cwd=ROOT, timeout=300)


def test_a_sweep_on_a_cluster_started_from_the_command_line(cluster, tmp_path):
    out, serial = tmp_path / "cluster.csv", tmp_path / "serial.csv"
    sweep = ("run", "humanoid", "--trial", "pnp", "--seeds", "2", "--set", "sigmas=(0.0, 2.0)")
    r = _repro(*sweep, "--out", str(out), env={"REPRO_SCHEDULER": cluster,
                                               "REPRO_SCHEDULER_TIMEOUT": "30"})
    assert r.returncode == 0, r.stderr
    assert f"connected to the Dask scheduler {cluster} (" in r.stderr
    assert r.stdout.strip().endswith(f"wrote 4 rows to {out} (0 resumed)")
    s = _repro(*sweep, "--workers", "1", "--out", str(serial), env={"REPRO_SCHEDULER": ""})
    assert s.returncode == 0, s.stderr
    a, b = read_results(out), read_results(serial)
    assert a.equals(b)  # the same rows, bit for bit, wherever they ran
