"""Two sweeps on one results file: they take turns, never lose rows, never run a trial twice."""

import concurrent.futures as cf
import multiprocessing as mp
import os
import time

import pandas as pd
import pytest

from repro.runner import ResultsLockedError, read_results, run_trials
from repro.runner.store import locked


def slow_counted_trial(config, seed):
    with open(config["log"], "a") as fh:  # one line per call, from any process
        fh.write(f"{config['tag']} {seed}\n")
    time.sleep(0.03)
    return {"v": seed % 1000, "tag": config["tag"]}


def _two_sweeps(tmp_path, cfg_a, cfg_b, n=8):
    out = tmp_path / "shared.csv"
    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context("fork")) as ex:
        fa = ex.submit(run_trials, slow_counted_trial, cfg_a, n, workers=1, out=out,
                       progress=False)
        fb = ex.submit(run_trials, slow_counted_trial, cfg_b, n, workers=1, out=out,
                       progress=False)
        return out, fa.result(timeout=60), fb.result(timeout=60)


def test_concurrent_sweeps_with_one_key_run_each_trial_once(tmp_path):
    log = tmp_path / "calls.log"
    cfg = {"log": str(log), "tag": "a"}
    out, a, b = _two_sweeps(tmp_path, cfg, cfg)
    assert len(log.read_text().splitlines()) == 8  # not 16
    pd.testing.assert_frame_equal(a, b)
    assert len(read_results(out)) == 8


def test_concurrent_sweeps_with_two_keys_keep_both(tmp_path):
    log = tmp_path / "calls.log"
    out, a, b = _two_sweeps(tmp_path, {"log": str(log), "tag": "a"},
                            {"log": str(log), "tag": "b"})
    assert len(log.read_text().splitlines()) == 16
    assert set(a["tag"]) == {"a"} and set(b["tag"]) == {"b"}
    stored = read_results(out)
    assert stored.groupby("tag").size().to_dict() == {"a": 8, "b": 8}


def test_a_sweep_waits_a_bounded_time_then_says_who_holds_the_lock(tmp_path):
    out = tmp_path / "held.csv"
    cfg = {"log": str(tmp_path / "calls.log"), "tag": "a"}
    with locked(out, timeout=1.0):
        t0 = time.monotonic()
        with pytest.raises(ResultsLockedError) as info:
            run_trials(slow_counted_trial, cfg, 2, workers=1, out=out, progress=False,
                       lock_timeout=0.3)
        assert time.monotonic() - t0 >= 0.3
    msg = str(info.value)
    assert msg == (f"{out}: another sweep (pid {os.getpid()}) is writing this file; gave up "
                   f"after waiting 0.3 s (lock_timeout)")
    assert not out.exists() and not (tmp_path / "calls.log").exists()
    assert len(run_trials(slow_counted_trial, cfg, 2, workers=1, out=out, progress=False)) == 2
