"""Sweeps on a real Dask LocalCluster (2 worker processes): same rows as serial, bit for bit,
through a worker killed mid-sweep and a trial that raises."""

import contextlib
import io
import os
import signal
import sys
import time

import cloudpickle
import numpy as np
import pandas as pd
import pytest

from repro.runner import (
    SweepError,
    TrialResultError,
    close_dask,
    read_results,
    run_trials,
    trial_seeds,
)
from repro.runner import workers as W

# the worker processes cannot import this test module: send its functions by value
cloudpickle.register_pickle_by_value(sys.modules[__name__])


STARTED = []


@pytest.fixture(scope="module")
def address():
    """The cluster ``REPRO_SCHEDULER=local`` makes (2 worker processes x 1 thread)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        W.client("local")
    STARTED.append(err.getvalue())
    try:
        yield W._CLUSTERS["local"].scheduler_address
    finally:
        close_dask()


@pytest.fixture(autouse=True)
def _no_env_scheduler(monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)


def rng_trial(config, seed):
    rng = np.random.default_rng(seed)
    if config.get("log"):
        with open(config["log"], "a") as fh:
            fh.write(f"{seed}\n")
    if seed in config.get("bad", ()):
        raise ArithmeticError(f"diverged at seed {seed}")
    victim = config.get("victim")
    if victim is not None and seed == victim:
        marker = os.path.join(config["dir"], "killed")
        if not os.path.exists(marker):
            with open(marker, "w") as fh:
                fh.write(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)  # this worker process dies mid-trial
    return [{"x": float(rng.normal(config.get("mu", 0.0), 1.0)), "u": float(rng.random()) * 1e-300,
             "s": ["NA", "", "nan"][seed % 3], "j": j} for j in range(2)]


def pid_trial(config, seed):
    return {"pid": os.getpid()}


def _bits(df):
    return df[["x", "u"]].to_numpy().tobytes()


def test_dask_rows_equal_serial_bit_for_bit(address):
    serial = run_trials(rng_trial, {"mu": 1.5}, 10, workers=1, progress=False)
    dask_ = run_trials(rng_trial, {"mu": 1.5}, 10, scheduler=address, progress=False)
    pd.testing.assert_frame_equal(serial, dask_, check_exact=True)
    assert _bits(serial) == _bits(dask_)


def test_worker_killed_mid_sweep_and_the_sweep_completes(address, tmp_path):
    seeds = trial_seeds(8)
    cfg = {"victim": seeds[3], "dir": str(tmp_path)}
    out = tmp_path / "k.csv"
    got = run_trials(rng_trial, cfg, 8, scheduler=address, out=out, progress=False)
    assert (tmp_path / "killed").exists()  # a worker did die in trial 3
    serial = run_trials(rng_trial, cfg, 8, workers=1, progress=False)  # no kill: marker exists
    pd.testing.assert_frame_equal(serial, got, check_exact=True)
    assert _bits(serial) == _bits(got)
    assert sorted(set(read_results(out)["trial"])) == list(range(8))


def test_trial_raising_for_one_seed_is_reported_and_the_rest_kept(address, tmp_path):
    seeds = trial_seeds(6)
    out = tmp_path / "f.csv"
    with pytest.raises(SweepError) as info:
        run_trials(rng_trial, {"bad": [seeds[4]]}, 6, scheduler=address, out=out,
                   progress=False)
    f, = info.value.failures
    assert (f.trial, f.seed, f.error) == (4, seeds[4], "ArithmeticError")
    assert f"trial 4 (seed {seeds[4]}): ArithmeticError: diverged at seed {seeds[4]}" in str(
        info.value)
    assert sorted(set(read_results(out)["trial"])) == [0, 1, 2, 3, 5]
    assert sorted(set(info.value.results["trial"])) == [0, 1, 2, 3, 5]


def test_resume_key_holds_config_and_trial_name_on_dask(address, tmp_path):
    out, log = tmp_path / "r.csv", tmp_path / "calls.log"
    a = run_trials(rng_trial, {"mu": 0.0, "log": str(log)}, 4, scheduler=address, out=out,
                   progress=False)
    b = run_trials(rng_trial, {"mu": 9.0, "log": str(log)}, 4, scheduler=address, out=out,
                   progress=False)
    assert len(log.read_text().splitlines()) == 8  # the other config reused nothing
    assert (b["x"] - a["x"]).round(9).eq(9.0).all()
    run_trials(rng_trial, {"mu": 9.0, "log": str(log)}, 4, scheduler=address, out=out,
               progress=False)
    assert len(log.read_text().splitlines()) == 8  # its own key: nothing to run
    stored = read_results(out)
    assert stored["config_hash"].nunique() == 2
    assert set(stored["trial_fn"]) == {f"{__name__}.rng_trial"}


def test_bad_result_stops_a_dask_sweep_at_once(address):
    with pytest.raises(TrialResultError, match="dict"):
        run_trials(_bad_result, None, 3, scheduler=address, progress=False)


def _bad_result(config, seed):
    return 42


def test_scheduler_from_the_environment(address, monkeypatch):
    W.client(address).wait_for_workers(2, timeout=60)  # one may be restarting after a kill
    pids = set(W.client(address).run(os.getpid).values())
    monkeypatch.setenv("REPRO_SCHEDULER", address)
    assert set(run_trials(pid_trial, None, 4, progress=False)["pid"]) <= pids
    # workers=1 means this process; an explicit scheduler wins over the environment
    assert set(run_trials(pid_trial, None, 2, workers=1, progress=False)["pid"]) == {os.getpid()}
    monkeypatch.setenv("REPRO_SCHEDULER", "tcp://127.0.0.1:1")
    assert set(run_trials(pid_trial, None, 2, scheduler=address, progress=False)["pid"]) <= pids
    assert os.getpid() not in pids


def test_repro_scheduler_local_is_a_two_process_cluster_with_stated_retries(address,
                                                                          monkeypatch):
    monkeypatch.setenv("REPRO_SCHEDULER", "local")
    cluster = W._CLUSTERS["local"]
    assert W.client("local") is W.client("local")  # made once per process
    got = run_trials(pid_trial, None, 4, progress=False)
    assert set(got["pid"]) <= set(W.client("local").run(os.getpid).values())
    W.client("local").wait_for_workers(2, timeout=30)  # one may be restarting after a kill
    workers = W.client("local").scheduler_info()["workers"].values()
    assert sorted(w["nthreads"] for w in workers) == [1, 1]
    assert all(w.process is not None for w in cluster.workers.values())  # processes=True
    assert cluster.scheduler.allowed_failures == W.ALLOWED_FAILURES == 3


def test_starting_the_local_cluster_says_so_in_one_line_with_its_dashboard(address):
    line, = STARTED[0].strip().splitlines()
    assert line.startswith("started a local Dask cluster (2 worker processes x 1 thread")
    assert "dashboard: http://127.0.0.1:" in line


def killer_trial(config, seed):
    """Trial ``config['killer']`` kills its worker process every time; the others take a
    moment (so they run beside it) and log when they finish."""
    if seed == config["killer"]:
        with open(config["tries"], "a") as fh:
            fh.write(f"{os.getpid()}\n")
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.3)
    x = float(np.random.default_rng(seed).random())
    with open(config["done"], "a") as fh:
        fh.write(f"{seed}\n")
    return {"x": x}


def test_a_trial_that_keeps_killing_its_worker_fails_alone_and_the_others_keep_their_rows(
        address, tmp_path):
    seeds = trial_seeds(5)
    cfg = {"killer": seeds[1], "tries": str(tmp_path / "tries.log"),
           "done": str(tmp_path / "done.log")}
    out = tmp_path / "k.csv"
    with pytest.raises(SweepError) as info:
        run_trials(killer_trial, cfg, 5, scheduler=address, out=out, progress=False)
    f, = info.value.failures  # the killer, and no innocent trial
    assert (f.trial, f.error) == (1, "KilledWorker")
    assert sorted(read_results(out)["trial"]) == [0, 2, 3, 4]
    done = (tmp_path / "done.log").read_text().split()
    assert sorted(done) == sorted(str(s) for i, s in enumerate(seeds) if i != 1)  # each once
    tries = len((tmp_path / "tries.log").read_text().splitlines())
    # the scheduler gives up after allowed-failures + 1 deaths (a worker it kills while its
    # nanny is still starting it counts without a new try); once more if a death was shared
    assert 1 <= tries <= 2 * (W.ALLOWED_FAILURES + 1)
