"""The trial runner: seeds, serial == parallel, keyed resumable output, failed trials."""

import dataclasses
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from repro.runner import (
    SweepError,
    TrialResultError,
    config_hash,
    read_results,
    run_grid,
    run_trials,
    scaled,
    trial_name,
    trial_seeds,
)


def noisy_trial(config, seed):
    rng = np.random.default_rng(seed)
    return {"x": float(rng.normal(config["mu"], 1.0)), "k": config["k"]}


def two_row_trial(config, seed):
    rng = np.random.default_rng(seed)
    return [{"step": i, "v": float(rng.random())} for i in range(2)]


CALLS = []
STOP_AT = {"n": None}


def counting_trial(config, seed):
    CALLS.append(seed)
    if STOP_AT["n"] is not None and len(CALLS) == STOP_AT["n"]:
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C in the middle of a sweep
        time.sleep(5)  # the interrupt arrives first
    return {"v": seed % 97, "mu": config.get("mu", 0)}


def other_counting_trial(config, seed):
    CALLS.append(seed)
    return {"w": seed % 89}


def failing_trial(config, seed):
    if seed in config["bad"]:
        raise ValueError(f"no convergence for seed {seed}")
    return {"v": seed % 97, "name": "ok"}


def mixed_trial(config, seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(0, 3))  # 0, 1 or 2 rows
    return [{"s": ["NA", "None", "nan", "", "\\N"][(seed + j) % 5], "f": float(rng.normal()),
             "b": bool(rng.random() < 0.5), "i": np.int64(seed % 1000 - 500),
             "n": None if j else 1.5} for j in range(k)]


@pytest.fixture(autouse=True)
def _no_env_scheduler(monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)
    STOP_AT["n"] = None
    CALLS.clear()


def test_seeds_are_reproducible_and_distinct():
    assert trial_seeds(5, 1) == trial_seeds(5, 1)
    assert len(set(trial_seeds(50, 1))) == 50
    assert trial_seeds(5, 1) != trial_seeds(5, 2)
    assert trial_seeds(3, 1) == trial_seeds(5, 1)[:3]


def test_serial_equals_processes():
    cfg = {"mu": 2.0, "k": 1}
    a = run_trials(noisy_trial, cfg, 6, workers=1, progress=False)
    b = run_trials(noisy_trial, cfg, 6, workers=2, progress=False)
    pd.testing.assert_frame_equal(a, b)
    assert list(a.columns) == ["trial", "seed", "x", "k"]
    assert a["seed"].tolist() == trial_seeds(6, 0)


def test_list_results_become_rows():
    df = run_trials(two_row_trial, None, 3, workers=1, progress=False)
    assert len(df) == 6 and set(df["step"]) == {0, 1}


def test_interrupted_sweep_resumes_without_repeats(tmp_path, sigint_raises):
    out = tmp_path / "sweep.csv"
    STOP_AT["n"] = 4
    with pytest.raises(KeyboardInterrupt) as info:
        run_trials(counting_trial, {}, 6, workers=1, out=out, progress=False)
    assert str(info.value) == (f"interrupted: 3 rows kept in {out}; rerun the same command "
                               "to resume")
    assert len(read_results(out)) == 3
    first = list(CALLS[:3])
    CALLS.clear()
    STOP_AT["n"] = None
    df = run_trials(counting_trial, {}, 6, workers=1, out=out, progress=False)
    assert len(CALLS) == 3 and not set(CALLS) & set(first)
    assert df["trial"].tolist() == list(range(6))
    assert not list(tmp_path.glob(".*tmp*"))


def test_resumed_frame_equals_fresh_frame(tmp_path):
    fresh = run_trials(mixed_trial, {}, 12, workers=1, progress=False)
    out = tmp_path / "r.csv"
    written = run_trials(mixed_trial, {}, 12, workers=1, out=out, progress=False)
    resumed = run_trials(mixed_trial, {}, 12, workers=1, out=out, progress=False)
    pd.testing.assert_frame_equal(written, resumed)
    pd.testing.assert_frame_equal(fresh.astype({"i": "int64"}), written)
    assert set(resumed["s"]) <= {"NA", "None", "nan", "", "\\N"}
    assert resumed["s"].notna().all()


# ---------------------------------------------------------------------- keys in one file
def test_rerun_with_another_config_runs_anew_and_keeps_both(tmp_path):
    out = tmp_path / "k.csv"
    a = run_trials(counting_trial, {"mu": 1}, 4, workers=1, out=out, progress=False)
    CALLS.clear()
    b = run_trials(counting_trial, {"mu": 2}, 4, workers=1, out=out, progress=False)
    assert len(CALLS) == 4  # nothing reused from the other config
    assert set(a["mu"]) == {1} and set(b["mu"]) == {2}  # each gets only its own rows
    stored = read_results(out)
    assert len(stored) == 8 and stored["config_hash"].nunique() == 2
    CALLS.clear()
    again = run_trials(counting_trial, {"mu": 1}, 4, workers=1, out=out, progress=False)
    assert CALLS == [] and again.equals(a)


def test_rerun_with_another_root_seed_keeps_the_first_rows(tmp_path):
    out = tmp_path / "k.csv"
    a = run_trials(counting_trial, {}, 3, root_seed=1, workers=1, out=out, progress=False)
    CALLS.clear()
    b = run_trials(counting_trial, {}, 3, root_seed=2, workers=1, out=out, progress=False)
    assert sorted(CALLS) == sorted(trial_seeds(3, 2))
    stored = read_results(out)
    assert sorted(stored["root_seed"]) == [1, 1, 1, 2, 2, 2]
    assert b["seed"].tolist() == trial_seeds(3, 2)
    CALLS.clear()
    assert run_trials(counting_trial, {}, 3, root_seed=1, workers=1, out=out,
                      progress=False).equals(a) and CALLS == []


def test_rerun_with_another_trial_function_and_more_or_fewer_seeds(tmp_path):
    out = tmp_path / "k.csv"
    run_trials(counting_trial, {}, 3, workers=1, out=out, progress=False)
    CALLS.clear()
    run_trials(other_counting_trial, {}, 3, workers=1, out=out, progress=False)
    assert len(CALLS) == 3
    CALLS.clear()
    more = run_trials(counting_trial, {}, 5, workers=1, out=out, progress=False)
    assert sorted(CALLS) == sorted(trial_seeds(5)[3:]) and len(more) == 5
    CALLS.clear()
    fewer = run_trials(counting_trial, {}, 2, workers=1, out=out, progress=False)
    assert CALLS == [] and fewer.equals(more.iloc[:2])
    assert read_results(out)["trial_fn"].value_counts().tolist() == [5, 3]


@dataclasses.dataclass(frozen=True)
class Cfg:
    a: float = 1.0
    arr: tuple = ()


def test_config_hash_is_stable_and_tells_configs_apart():
    assert config_hash({"a": 1, "b": 2}) == config_hash({"b": 2, "a": 1})
    assert config_hash(Cfg()) != config_hash(Cfg(a=1.0000000000000002))
    big = np.zeros(5000)
    big2 = big.copy()
    big2[2500] = 1e-9  # invisible in the abbreviated repr
    assert repr(big) == repr(big2) and config_hash(Cfg(arr=(big,))) != config_hash(Cfg(arr=(big2,)))
    code = ("import dataclasses; from repro.runner import config_hash; "
            "print(config_hash({'s': {3, 1, 2}, 'x': (0.1, None, 'a')}))")
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={"PYTHONHASHSEED": h}).stdout for h in ("1", "2")}
    assert outs == {config_hash({"s": {1, 2, 3}, "x": (0.1, None, "a")}) + "\n"}


def test_config_with_unstable_repr_is_refused():
    with pytest.raises(TypeError, match="memory address"):
        config_hash({"obj": object()})


# ---------------------------------------------------------------------- failing trials
@pytest.mark.parametrize("workers", [1, 2])
def test_raising_trial_is_reported_and_the_rest_kept(tmp_path, workers):
    seeds = trial_seeds(6)
    out = tmp_path / "f.csv"
    cfg = {"bad": {seeds[2], seeds[4]}}
    with pytest.raises(SweepError) as info:
        run_trials(failing_trial, cfg, 6, workers=workers, out=out, progress=False)
    err = info.value
    assert isinstance(err, RuntimeError)
    assert [(f.trial, f.seed, f.error) for f in err.failures] == [
        (2, seeds[2], "ValueError"), (4, seeds[4], "ValueError")]
    assert f"trial 2 (seed {seeds[2]}): ValueError: no convergence for seed {seeds[2]}" in str(err)
    assert "\n" not in str(err) and "failing_trial" in str(err)
    assert "Traceback" in err.failures[0].traceback
    assert err.results["trial"].tolist() == [0, 1, 3, 5]
    assert sorted(read_results(out)["trial"]) == [0, 1, 3, 5]


def test_rerun_after_a_failure_runs_only_the_failed_trials(tmp_path):
    out = tmp_path / "f.csv"
    bad = trial_seeds(4)[1]
    with pytest.raises(SweepError):
        run_trials(failing_trial, {"bad": {bad}}, 4, workers=1, out=out, progress=False)
    # the trial is fixed in the code, the config is the same: only trial 1 runs
    with pytest.raises(SweepError) as info:
        run_trials(failing_trial, {"bad": {bad}}, 4, workers=1, out=out, progress=False)
    assert [f.trial for f in info.value.failures] == [1]


def test_run_grid_goes_on_past_a_failing_config():
    bad = trial_seeds(3)[0]
    with pytest.raises(SweepError) as info:
        run_grid(failing_trial, [{"bad": {bad}}, {"bad": set()}], 3, workers=1, progress=False)
    assert len(info.value.failures) == 1 and len(info.value.results) == 5


def test_bad_trial_result_stops_at_once_and_scale(monkeypatch, tmp_path):
    with pytest.raises(TypeError, match="dict"):
        run_trials(lambda c, s: 3, None, 1, workers=1, progress=False)
    with pytest.raises(TrialResultError, match="reserved"):
        run_trials(lambda c, s: {"seed": 1}, None, 1, workers=1, progress=False)
    with pytest.raises(TrialResultError, match="column 'a': a ndarray cannot be stored"):
        run_trials(lambda c, s: {"a": np.zeros(2)}, None, 2, workers=1, out=tmp_path / "a.csv",
                   progress=False)
    # without out any value may be returned
    assert run_trials(lambda c, s: {"a": np.zeros(2)}, None, 1, workers=1,
                      progress=False)["a"][0].shape == (2,)
    monkeypatch.setenv("REPRO_SCALE", "3")
    assert scaled(10) == 30
    monkeypatch.setenv("REPRO_SCALE", "zero")
    with pytest.raises(ValueError, match="REPRO_SCALE"):
        scaled(10)


@pytest.mark.parametrize(("kwargs", "exc", "match"), [
    ({"n_seeds": -1}, ValueError, "n_seeds must be >= 0"),
    ({"n_seeds": 2.5}, TypeError, "n_seeds must be an integer"),
    ({"root_seed": -3}, ValueError, "root_seed must be >= 0"),
    ({"workers": 0}, ValueError, "workers must be >= 1"),
    ({"out": "x.parquet"}, ValueError, "out must be a .csv file"),
    ({"lock_timeout": float("nan")}, ValueError, "lock_timeout"),
    ({"scheduler": "bogus"}, RuntimeError, "not a Dask scheduler address"),
])
def test_bad_arguments_are_one_line(kwargs, exc, match):
    args = {"n_seeds": 2, "workers": 1, **kwargs}
    n = args.pop("n_seeds")
    with pytest.raises(exc, match=match) as info:
        run_trials(counting_trial, {}, n, progress=False, **args)
    assert "\n" not in str(info.value)


def test_partial_trials_are_keyed_by_their_arguments(tmp_path):
    import functools

    out = tmp_path / "p.csv"
    a = functools.partial(failing_trial)
    b = functools.partial(counting_trial, {"mu": 3})
    assert trial_name(a) == f"partial({__name__}.failing_trial, tuple[], dict{{}})"
    run_trials(functools.partial(two_row_trial), None, 2, workers=1, out=out, progress=False)
    run_trials(lambda c, s: b(s), None, 2, workers=1, out=out, progress=False)
    assert read_results(out)["trial_fn"].nunique() == 2
