"""``python -m repro run``: scheduler and results-file errors are one line, exit status 2."""

import os
import subprocess
import sys


def _run(*args, env=None, code=None):
    cmd = [sys.executable, "-c", code] if code else [sys.executable, "-m", "repro", *args]
    return subprocess.run(cmd, capture_output=True, text=True,
                          env={**os.environ, "REPRO_SCHEDULER": "", **(env or {})})


def _one_line_error(r, *needles):
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    for n in needles:
        assert n in lines[0]


def test_unreachable_scheduler_is_one_line():
    r = _run("run", "porta", "--seeds", "1", "--scheduler", "tcp://127.0.0.1:1",
             env={"REPRO_SCHEDULER_TIMEOUT": "1"})
    _one_line_error(r, "scheduler 'tcp://127.0.0.1:1': cannot connect within 1 s")


def test_malformed_scheduler_from_the_environment_is_one_line():
    r = _run("run", "porta", "--seeds", "1", env={"REPRO_SCHEDULER": "my-cluster"})
    _one_line_error(r, "REPRO_SCHEDULER='my-cluster': not a Dask scheduler address")


def test_scheduler_without_dask_installed_is_one_line():
    code = ("import sys; sys.modules['distributed'] = None; from repro.cli import main; "
            "sys.exit(main(['run', 'porta', '--seeds', '1', '--scheduler', 'local']))")
    r = _run(code=code)
    _one_line_error(r, "the 'distributed' package is not installed")


def test_foreign_out_file_is_one_line_and_left_alone(tmp_path):
    out = tmp_path / "old.csv"
    out.write_text("trial,seed,x\n0,1,4.998e-08\n1,2\n")
    r = _run("run", "porta", "--seeds", "2", "--out", str(out))
    _one_line_error(r, str(out), "not a repro results file")
    assert out.read_text() == "trial,seed,x\n0,1,4.998e-08\n1,2\n"
