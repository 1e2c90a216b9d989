"""The runner's plumbing pinned with fakes (no processes): the pool loop's bookkeeping and
its shutdown or kill, kill_pool and local_pool, closing Dask clients, run_grid's
concatenation and error, REPRO_SCALE, the interrupt and failure texts, and the reasons the
results file's errors give."""

from __future__ import annotations

import concurrent.futures as cf
import errno
import os
import stat
from concurrent.futures.process import BrokenProcessPool

import pandas as pd
import pytest

from repro.runner import outfile, sweep
from repro.runner import workers as W


class FakePool:
    """submit() runs nothing: trial 1's future fails as a dead worker's would."""

    def __init__(self):
        self.shutdowns = []

    def submit(self, fn, trial, config, i, seed, *args):
        f = cf.Future()
        if i == 1:
            f.set_exception(BrokenProcessPool("a worker died"))
        else:
            f.set_result(([{"i": i, "seed": seed}], None))
        return f

    def shutdown(self, **kw):
        self.shutdowns.append(kw)


def test_run_pool_records_a_dead_worker_as_that_trials_failure(monkeypatch):
    killed = []
    monkeypatch.setattr(W, "kill_pool", killed.append)
    pool, got = FakePool(), {}
    sweep._run_pool(pool, len, None, [0, 1, 2], [10, 11, 12], ("store", "fn", "hash"),
                    lambda i, rows, failure: got.__setitem__(i, (rows, failure)))
    assert got[0] == ([{"i": 0, "seed": 10}], None) and got[2][0] == [{"i": 2, "seed": 12}]
    rows, failure = got[1]
    assert rows is None
    assert failure == sweep.TrialFailure("fn", "hash", 1, 11, "BrokenProcessPool",
                                         "a worker died")
    assert pool.shutdowns == [{"wait": True}] and killed == []


def test_run_pool_kills_the_pool_when_the_loop_stops(monkeypatch):
    killed = []
    monkeypatch.setattr(W, "kill_pool", killed.append)
    pool = FakePool()

    def finish(i, rows, failure):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep._run_pool(pool, len, None, [0], [10], ("store", "fn", "hash"), finish)
    assert killed == [pool] and pool.shutdowns == []


class FakeProc:
    def __init__(self, alive):
        self.alive, self.calls = alive, []

    def is_alive(self):
        return self.alive

    def kill(self):
        self.calls.append("kill")

    def join(self, timeout=None):
        self.calls.append(("join", timeout))


def test_kill_pool_cancels_and_kills_its_workers():
    pool = FakePool()
    pool._processes = {1: FakeProc(True), 2: FakeProc(False)}
    procs = list(pool._processes.values())
    W.kill_pool(pool)
    assert pool.shutdowns == [{"wait": False, "cancel_futures": True}]
    assert procs[0].calls == ["kill", ("join", 5)] and procs[1].calls == [("join", 5)]
    bare = FakePool()  # a pool without worker processes (none started yet)
    W.kill_pool(bare)
    assert bare.shutdowns == [{"wait": False, "cancel_futures": True}]


def test_local_pool_workers_die_with_this_process():
    pool = W.local_pool(3)
    try:
        assert pool._max_workers == 3
        assert pool._initializer is W._die_with_parent and pool._initargs == (os.getpid(),)
    finally:
        pool.shutdown()


def test_close_dask_closes_every_client_and_cluster(monkeypatch):
    closed = []

    class Closing:
        def __init__(self, name, fail=False):
            self.name, self.fail = name, fail

        def close(self):
            closed.append(self.name)
            if self.fail:
                raise OSError("already gone")

    clients = {"a": Closing("client a", fail=True), "b": Closing("client b")}
    clusters = {"a": Closing("cluster a")}
    monkeypatch.setattr(W, "_CLIENTS", clients)
    monkeypatch.setattr(W, "_CLUSTERS", clusters)
    W.close_dask()
    assert closed == ["client a", "client b", "cluster a"]
    assert clients == {} and clusters == {}


def test_run_grid_hands_on_its_arguments_and_concatenates(monkeypatch):
    calls = []

    def run_trials(trial, c, n, **kw):
        calls.append((c, n, kw))
        if c == "bad":
            raise sweep.SweepError([sweep.TrialFailure("f", "h", 0, 1, "E", "m")], n,
                                   pd.DataFrame({"c": [c]}))
        return pd.DataFrame({"c": [c] * n})

    monkeypatch.setattr(sweep, "run_trials", run_trials)
    df = sweep.run_grid(len, ["x", "y"], 2, workers=1, out="o.csv")
    assert calls == [("x", 2, {"workers": 1, "out": "o.csv"}), ("y", 2, {"workers": 1,
                                                                          "out": "o.csv"})]
    assert df["c"].tolist() == ["x", "x", "y", "y"] and df.index.tolist() == [0, 1, 2, 3]
    with pytest.raises(sweep.SweepError) as e:
        sweep.run_grid(len, ["x", "bad", "y"], 2, out="o.csv")
    assert e.value.n_trials == 6 and e.value.out == "o.csv"
    assert e.value.results["c"].tolist() == ["x", "x", "bad", "y", "y"]
    assert e.value.results.index.tolist() == [0, 1, 2, 3, 4]
    monkeypatch.setattr(sweep, "run_trials", lambda t, c, n, **kw: pd.DataFrame())
    assert sweep.run_grid(len, ["x"], 2).empty


def test_repro_scale(monkeypatch):
    monkeypatch.delenv("REPRO_SCALE", raising=False)
    assert sweep.scaled(7) == 7
    monkeypatch.setenv("REPRO_SCALE", "1")
    assert sweep.scaled(7) == 7
    monkeypatch.setenv("REPRO_SCALE", "2")
    assert sweep.scaled(7) == 14
    monkeypatch.setenv("REPRO_SCALE", "0")
    with pytest.raises(ValueError) as e:
        sweep.scaled(7)
    assert str(e.value) == "REPRO_SCALE must be a whole number >= 1, got '0'"


def test_interrupt_and_failure_texts():
    assert str(sweep.SweepInterrupted(0, 3, 10, None)) == (
        "interrupted after 3 of 10 trials: nothing is kept without an out file (give one to "
        "make a sweep resumable)")
    f = sweep._failure("fn", "hash", 4, 9, KeyboardInterrupt())
    assert (f.trial_fn, f.config_hash, f.trial, f.seed, f.error, f.message) == (
        "fn", "hash", 4, 9, "KeyboardInterrupt", "the trial raised KeyboardInterrupt")


def test_kept_rows_without_a_file_counts_the_rows_done():
    done = {0: (5, [{"a": 1}, {"a": 2}]), 3: (8, [{"a": 3}])}
    assert sweep._kept_rows(None, None, done) == 3


def test_kinds_of_file_and_reasons():
    assert outfile._kind(stat.S_IFSOCK | 0o600) == "a socket"
    assert outfile._kind(stat.S_IFBLK | 0o600) == "a device"
    assert outfile._kind(stat.S_IFCHR | 0o600) == "a device"
    assert outfile._kind(stat.S_IFLNK | 0o777) == "not a regular file"
    assert outfile.why(OSError(errno.ENOSPC, "No space")) == "no space left on the device"
    assert outfile.why(OSError(errno.EIO, "Input/output   error")) == "Input/output error"
    assert outfile.why(OSError("a plain   message")) == "a plain message"
