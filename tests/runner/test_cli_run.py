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


def test_ctrl_c_during_a_sweep_is_one_line_and_the_rerun_resumes(tmp_path):
    """SIGINT to ``repro run`` (what Ctrl-C sends): no traceback, one line saying how many
    rows were kept and how to resume; the same command then resumes them."""
    import signal
    import time

    from repro.runner import read_results

    out = tmp_path / "pnp.csv"
    cmd = [sys.executable, "-m", "repro", "run", "humanoid", "--trial", "pnp", "--seeds", "400",
           "--workers", "1", "--set", "sigmas=(0.0, 1.0)", "--out", str(out)]
    env = {**os.environ, "REPRO_SCHEDULER": ""}
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # SIGINT at its default in the child, as a terminal user's process has it, also when
    # the test run inherited it ignored (nohup, cmd &)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and p.poll() is None:
            if out.exists():
                try:
                    if len(read_results(out)) >= 4:
                        break
                except Exception:  # noqa: BLE001 - caught between two writes: look again
                    pass
            time.sleep(0.1)
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, stderr
    assert "Traceback" not in stderr
    last = stderr.replace("\r", "\n").strip().splitlines()[-1]
    kept = len(read_results(out))
    assert last == f"interrupted: {kept} rows kept in {out}; rerun the same command to resume"
    r = subprocess.run([*cmd[:cmd.index("400")], "3", *cmd[cmd.index("400") + 1:]],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().endswith(f"wrote 6 rows to {out} ({min(kept, 6)} resumed)")
