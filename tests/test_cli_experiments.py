"""``python -m repro run NAME``: every registered experiment, its trials, ``--set``."""

import importlib

import pytest

from repro.cli import main
from repro.experiments import EXPERIMENTS

# one small trial of each experiment (tiny config overrides)
SMALL = {
    "martin": ["--trial", "state_changes", "--set", "c1_x_end=9.0"],
    "krose": ["--trial", "risk", "--set", "q_max=1", "--set", "markov_q=1"],
    "porta": ["--set", "n_particles=30", "--set", "n_images=2"],
    "kluge": ["--trial", "tc1", "--set", "n_people=2", "--set", "n_cycles=4"],
    "humanoid": ["--trial", "open_loop", "--set", "distance=0.2"],
}


def _run(capsys, *argv):
    rc = main(["run", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_every_experiment_runs_one_small_trial(name, capsys):
    rc, out, err = _run(capsys, name, "--seeds", "1", "--workers", "1", *SMALL[name])
    assert rc == 0, err
    assert "seed" in out and "count" in out  # the summary table of one trial


def test_every_registered_experiment_is_in_the_tests_and_lists_its_trials():
    assert set(SMALL) == set(EXPERIMENTS)
    for name, (module, trials) in EXPERIMENTS.items():
        mod = importlib.import_module(module)
        assert tuple(mod.TRIALS) == trials, name
        assert all(callable(f) for f in mod.TRIALS.values())
        assert callable(mod.default_config)


def test_help_lists_experiments_and_trials(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    flat = " ".join(out.split())
    for name, (_, trials) in EXPERIMENTS.items():
        assert f"{name}: {', '.join(trials)}" in flat


def test_unknown_trial_lists_the_choices(capsys):
    rc, _, err = _run(capsys, "kluge", "--trial", "nope")
    assert rc == 2
    assert err.strip() == ("error: experiment 'kluge' has no trial 'nope'; choose from: tc1, "
                           "following, guide, scale")


@pytest.mark.parametrize("helper", ["martin_map", "martin_sensor", "martin_metrics",
                                    "martin_truth", "nope"])
def test_helpers_are_not_experiments(helper, capsys):
    rc, _, err = _run(capsys, helper)
    assert rc == 2
    assert err.strip() == (f"error: no experiment {helper!r}; available: martin, krose, "
                           "porta, kluge, humanoid")


@pytest.mark.parametrize("setting, match", [
    ("nofield=1", "SceneConfig has no field 'nofield'"),
    ("n_people", "expected key=value"),
])
def test_bad_set_is_one_line(setting, match, capsys):
    rc, _, err = _run(capsys, "kluge", "--set", setting)
    assert rc == 2 and len(err.strip().splitlines()) == 1 and match in err


def test_kluge_scale_trial_runs_from_the_command_line(capsys):
    rc, out, err = _run(capsys, "kluge", "--trial", "scale", "--seeds", "1", "--workers", "1",
                        "--set", "n_people=30", "--set", "n_cycles=3")
    assert rc == 0, err
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.strip()}
    assert float(rows["n_people"][1]) == 1 and float(rows["n_people"][2]) == 30  # count, mean
    assert float(rows["n_cycles"][2]) == 3
    for col in ("world_ms", "scan_ms", "segmentation_ms", "association_ms", "mota",
                "num_switches"):
        assert col in rows


def test_set_changes_the_config(capsys):
    rc, out, err = _run(capsys, "humanoid", "--trial", "pnp", "--seeds", "1", "--workers", "1",
                        "--set", "sigmas=(0.0, 2.0)")
    assert rc == 0, err
    row = next(line.split() for line in out.splitlines() if line.startswith("sigma_px"))
    assert float(row[1]) == 2.0 and float(row[-1]) == 2.0  # two rows; largest sigma 2 px
