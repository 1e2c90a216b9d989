"""The trial runner: seeds, serial == parallel, atomic resumable output."""

import numpy as np
import pandas as pd
import pytest

from repro.runner import run_trials, scaled, trial_seeds


def noisy_trial(config, seed):
    rng = np.random.default_rng(seed)
    return {"x": float(rng.normal(config["mu"], 1.0)), "k": config["k"]}


def two_row_trial(config, seed):
    rng = np.random.default_rng(seed)
    return [{"step": i, "v": float(rng.random())} for i in range(2)]


CALLS = []


def counting_trial(config, seed):
    CALLS.append(seed)
    if config.get("fail_at") is not None and len(CALLS) == config["fail_at"]:
        raise KeyboardInterrupt  # an interruption in the middle of a sweep
    return {"v": seed % 97}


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


def test_interrupted_sweep_resumes_without_repeats(tmp_path):
    out = tmp_path / "sweep.csv"
    CALLS.clear()
    with pytest.raises(KeyboardInterrupt):
        run_trials(counting_trial, {"fail_at": 4}, 6, workers=1, out=out, progress=False)
    assert len(pd.read_csv(out)) == 3
    first = list(CALLS[:3])
    CALLS.clear()
    df = run_trials(counting_trial, {"fail_at": None}, 6, workers=1, out=out, progress=False)
    assert len(CALLS) == 3 and not set(CALLS) & set(first)
    assert df["trial"].tolist() == list(range(6))
    assert not list(tmp_path.glob(".*tmp*"))


def test_bad_trial_result_and_scale(monkeypatch):
    with pytest.raises(TypeError, match="dict"):
        run_trials(lambda c, s: 3, None, 1, workers=1, progress=False)
    monkeypatch.setenv("REPRO_SCALE", "3")
    assert scaled(10) == 30
    monkeypatch.setenv("REPRO_SCALE", "zero")
    with pytest.raises(ValueError, match="REPRO_SCALE"):
        scaled(10)
