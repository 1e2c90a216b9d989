"""The code that runs only inside worker processes, called here in this process with fakes.

A trial in a local pool or on a Dask worker goes through ``_die_with_parent`` (the pool's
initializer), ``_call_payload`` and ``_call_dask`` in another process, where mutation testing
cannot see that a test reached them; ``write_csv_atomic`` is public API no sweep uses. Each is
pinned here by hand: the signal it ignores and the ``prctl`` call it makes, the watch thread it
starts when that call fails and the exit code it ends the worker with, the arguments a payload
is unpacked into, what a Dask task leaves with the scheduler, and the bytes of a CSV file.
"""

from __future__ import annotations

import signal
import sys
import types

import cloudpickle
import numpy as np
import pandas as pd
import pytest

from repro.runner import ResultsFileError, on_dask, outfile, sweep
from repro.runner import workers as W


# ------------------------------------------------------------------- write_csv_atomic
def test_write_csv_atomic_writes_the_frame_without_its_index_in_utf8(tmp_path):
    df = pd.DataFrame({"a": [1, 2], "name": ["é", "x"]}, index=[7, 8])
    path = tmp_path / "sub" / "t.csv"
    outfile.write_csv_atomic(df, path)
    assert path.read_bytes() == "a,name\n1,é\n2,x\n".encode()
    assert sorted(p.name for p in path.parent.iterdir()) == ["t.csv"]  # no temporary left


def test_write_csv_atomic_names_the_csv_file_when_it_cannot_write(tmp_path):
    target = tmp_path / "t.csv"
    target.mkdir()  # a directory in the way: the rename onto it fails
    with pytest.raises(ResultsFileError) as e:
        outfile.write_csv_atomic(pd.DataFrame({"a": [1]}), target)
    assert str(e.value).startswith(f"{target}: cannot write the CSV file (")
    assert str(e.value).endswith("); the file is left as it was")


# -------------------------------------------------------------------- _call_payload
def _trial(config, seed):
    return {"config": config["k"], "s": seed, "n": np.int64(5)}


def _failing(config, seed):
    raise ValueError(f"bad {config['k']} {seed}")


def test_call_payload_runs_the_pickled_trial_with_its_config_and_seed():
    payload = cloudpickle.dumps((_trial, {"k": "c1"}))
    rows, failure = sweep._call_payload(payload, 3, 17, True, "fn", "hash")
    assert failure is None
    assert rows == [{"config": "c1", "s": 17, "n": 5}]
    assert type(rows[0]["n"]) is int  # store=True: numpy scalars become Python ones
    rows, _ = sweep._call_payload(payload, 3, 17, False, "fn", "hash")
    assert type(rows[0]["n"]) is np.int64  # store=False: kept as returned


def test_call_payload_reports_a_failure_with_its_index_seed_name_and_hash():
    payload = cloudpickle.dumps((_failing, {"k": "c2"}))
    rows, failure = sweep._call_payload(payload, 4, 21, True, "fn", "hash")
    assert rows is None
    assert (failure.trial_fn, failure.config_hash, failure.trial, failure.seed,
            failure.error, failure.message) == ("fn", "hash", 4, 21, "ValueError", "bad c2 21")


# ----------------------------------------------------------------------- _call_dask
class _FakeDistributed:
    """``distributed.Event`` and ``distributed.Variable`` as plain records."""

    def __init__(self, already_set=()):
        self.events, self.values, self.is_set_asked = set(already_set), {}, []
        fake = self

        class Event:
            def __init__(self, name):
                self.name = name

            def is_set(self):
                fake.is_set_asked.append(self.name)
                return self.name in fake.events

            def set(self):
                fake.events.add(self.name)

        class Variable:
            def __init__(self, name):
                self.name = name

            def set(self, value):
                fake.values[self.name] = value

        self.module = types.SimpleNamespace(Event=Event, Variable=Variable)


def test_call_dask_leaves_the_pickled_outcome_with_the_scheduler_and_flags_it(monkeypatch):
    fake = _FakeDistributed()
    monkeypatch.setitem(sys.modules, "distributed", fake.module)
    payload = cloudpickle.dumps((_trial, {"k": "c3"}))
    assert on_dask._call_dask(payload, 2, 9, True, "fn", "hash", "var-2") is None
    assert fake.is_set_asked == ["var-2"] and fake.events == {"var-2"}
    assert list(fake.values) == ["var-2"]
    out = cloudpickle.loads(fake.values["var-2"])
    assert out == ([{"config": "c3", "s": 9, "n": 5}], None)
    assert type(out[0][0]["n"]) is int  # stored: the numpy scalar became a Python int
    fake = _FakeDistributed()
    monkeypatch.setitem(sys.modules, "distributed", fake.module)
    on_dask._call_dask(payload, 2, 9, False, "fn", "hash", "var-3")
    assert type(cloudpickle.loads(fake.values["var-3"])[0][0]["n"]) is np.int64
    fake = _FakeDistributed()
    monkeypatch.setitem(sys.modules, "distributed", fake.module)
    on_dask._call_dask(cloudpickle.dumps((_failing, {"k": "c4"})), 5, 8, True, "fn", "hash",
                       "var-5")
    rows, failure = cloudpickle.loads(fake.values["var-5"])
    assert rows is None
    assert (failure.trial_fn, failure.config_hash, failure.trial, failure.seed,
            failure.message) == ("fn", "hash", 5, 8, "bad c4 8")


def test_call_dask_does_not_run_a_trial_whose_result_is_already_kept(monkeypatch):
    fake = _FakeDistributed(already_set={"var-1"})
    monkeypatch.setitem(sys.modules, "distributed", fake.module)
    ran = []
    monkeypatch.setattr(on_dask, "_call_payload", lambda *a: ran.append(a))
    assert on_dask._call_dask(b"unused", 1, 9, True, "fn", "hash", "var-1") is None
    assert ran == [] and fake.values == {} and fake.is_set_asked == ["var-1"]


# ----------------------------------------------------------------- _die_with_parent
class _Exit(Exception):
    pass


class _World:
    """Fakes of everything ``_die_with_parent`` touches, and what it did to them."""

    def __init__(self, monkeypatch, *, platform="linux", prctl=0, cdll_error=None,
                 ppids=(100,)):
        self.signals, self.cdll, self.prctl, self.threads, self.sleeps = [], [], [], [], []
        self.ppids = list(ppids)
        world = self

        class Libc:
            def prctl(self, *args):
                world.prctl.append(args)
                return prctl

        def cdll(*args, **kw):
            world.cdll.append((args, kw))
            if cdll_error is not None:
                raise cdll_error
            return Libc()

        class Thread:
            def __init__(self, **kw):
                self.kw = kw

            def start(self):
                world.threads.append(self.kw)

        def getppid():
            return self.ppids.pop(0) if len(self.ppids) > 1 else self.ppids[0]

        def exit_(code):
            raise _Exit(code)

        monkeypatch.setattr(W.signal, "signal", lambda *a: self.signals.append(a))
        monkeypatch.setattr(W.sys, "platform", platform)
        monkeypatch.setattr(W.ctypes, "CDLL", cdll)
        monkeypatch.setattr(W.threading, "Thread", Thread)
        monkeypatch.setattr(W.os, "getppid", getppid)
        monkeypatch.setattr(W.os, "_exit", exit_)
        monkeypatch.setattr(W.time, "sleep", self.sleeps.append)


def test_die_with_parent_ignores_ctrl_c_and_arms_the_death_signal_on_linux(monkeypatch):
    w = _World(monkeypatch)
    W._die_with_parent(100)
    assert w.signals == [(signal.SIGINT, signal.SIG_IGN)]
    assert [args for args, _ in w.cdll] == [(None,)]
    assert w.prctl == [(1, 9, 0, 0, 0)]  # prctl(PR_SET_PDEATHSIG, SIGKILL, 0, 0, 0)
    assert all(type(a) is int for a in w.prctl[0])
    assert w.threads == []  # armed: no watch thread


def _watch(w):
    """The one watch thread started, checked, and its loop run against ``w.ppids``."""
    assert len(w.threads) == 1
    kw = w.threads[0]
    assert set(kw) == {"target", "name", "daemon"}
    assert kw["name"] == "repro-parent-watch" and kw["daemon"] is True
    with pytest.raises(_Exit) as e:
        kw["target"]()
    assert e.value.args == (1,)
    return w.sleeps


@pytest.mark.parametrize("how", ["prctl fails", "no libc", "no prctl", "not linux"])
def test_die_with_parent_starts_a_watch_thread_when_the_signal_cannot_be_armed(monkeypatch,
                                                                              how):
    w = _World(monkeypatch, platform="darwin" if how == "not linux" else "linux",
               prctl=-1 if how == "prctl fails" else 0,
               cdll_error={"no libc": OSError("no libc"),
                           "no prctl": AttributeError("prctl")}.get(how),
               ppids=(100, 100, 100, 100, 1))
    W._die_with_parent(100)
    assert w.signals == [(signal.SIGINT, signal.SIG_IGN)]
    if how == "not linux":
        assert w.cdll == [] and w.prctl == []
    # the watch polls getppid() every 0.5 s while it is the parent, then exits with code 1
    assert _watch(w) == [0.5, 0.5, 0.5]


def test_die_with_parent_exits_at_once_if_the_parent_is_already_gone(monkeypatch):
    w = _World(monkeypatch, ppids=(1,))
    with pytest.raises(_Exit) as e:
        W._die_with_parent(100)
    assert e.value.args == (1,)
    assert w.prctl == [(1, 9, 0, 0, 0)] and w.threads == []


def test_die_with_parent_prctl_returning_one_is_not_armed(monkeypatch):
    w = _World(monkeypatch, prctl=1, ppids=(100, 100, 1))
    W._die_with_parent(100)
    assert _watch(w) == [0.5]
