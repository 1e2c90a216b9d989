"""Command line: one clear error line and exit status 2 for bad input."""

import subprocess
import sys


def _run(*args):
    return subprocess.run([sys.executable, "-m", "repro", *args], capture_output=True, text=True)


def test_unknown_benchmark_is_one_line():
    r = _run("bench", "nope")
    assert r.returncode == 2 and "no benchmark module 'nope'" in r.stderr
    assert "Traceback" not in r.stderr


def test_unknown_experiment_is_one_line():
    r = _run("run", "nope")
    assert r.returncode == 2 and "no experiment 'nope'" in r.stderr


def test_claims_prints_markdown():
    r = _run("claims")
    assert r.returncode == 0 and " rows: " in r.stdout.splitlines()[0]
    assert "| item | claim |" in r.stdout and "**reproduced**:" in r.stdout


def test_bench_sensors_prints_table():
    r = _run("bench", "sensors")
    assert r.returncode == 0
    assert "laser scan, 361 beams" in r.stdout and "x |" in r.stdout
