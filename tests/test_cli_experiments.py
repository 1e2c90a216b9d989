"""``python -m repro run NAME``: every trial ``repro run --help`` lists runs from the command
line at a small size, stores its rows and resumes them; the summary compares what the trial
compares; errors are one line."""

import importlib

import pytest

from repro.cli import main
from repro.experiments import EXPERIMENTS

KROSE = ["--set", "width=32", "--set", "height=8", "--set", "markov_q=1", "--set", "maxiter=5",
         "--set", "step_m=2.0"]
# every listed trial at a small size (tiny config overrides)
SMALL = {
    ("martin", "state_changes"): ["--set", "c1_x_end=9.0"],
    ("martin", "localization"): ["--set", "n_steps=5"],
    ("krose", "risk"): [*KROSE, "--set", "q_max=2", "--set", "n_components=4",
                        "--set", "selection_components=(4,)"],
    ("krose", "markov"): [*KROSE, "--set", "q_max=2", "--set", "n_components=4",
                          "--set", "selection_components=(4,)", "--set", "markov_cell=0.5"],
    ("krose", "change"): [*KROSE, "--set", "q_max=3", "--set", "n_components=4",
                          "--set", "selection_components=(4,)"],
    ("porta", "trial"): ["--set", "n_particles=20", "--set", "n_images=2", "--set", "width=16",
                         "--set", "height=12"],
    ("kluge", "tc1"): ["--set", "n_people=2", "--set", "n_cycles=4"],
    ("kluge", "following"): ["--set", "n_people=2", "--set", "n_cycles=4"],
    ("kluge", "guide"): ["--set", "n_people=2"],
    ("kluge", "scale"): ["--set", "n_people=30", "--set", "n_cycles=3"],
    ("humanoid", "pnp"): ["--set", "sigmas=(0.0, 2.0)"],
    ("humanoid", "open_loop"): ["--set", "distance=0.2"],
    ("humanoid", "closed_loop"): [],
}
# still failing on this branch; their paper helpers' fix turns these green
PORT = {("martin", "localization"): "needs cfg.sensor_tables: a config factory that builds them",
        ("kluge", "guide"): "its rows hold a Scene: a scalar summary or a TRIAL_OBJECTS "
                            "declaration"}
LISTED = [(name, trial) for name, (_, trials) in EXPERIMENTS.items() for trial in trials]


def _run(capsys, *argv):
    rc = main(["run", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


def _param(name, trial):
    marks = [pytest.mark.xfail(strict=True, reason="fixed by the paper port")] \
        if (name, trial) in PORT else []
    return pytest.param(name, trial, marks=marks, id=f"{name}-{trial}")


@pytest.mark.parametrize("name, trial", [_param(n, t) for n, t in LISTED])
def test_every_listed_trial_runs_stores_and_resumes(name, trial, capsys, tmp_path,
                                                    monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)
    out = tmp_path / f"{name}-{trial}.csv"
    argv = [name, "--trial", trial, "--seeds", "1", "--workers", "1", *SMALL[(name, trial)]]
    rc, stdout, err = _run(capsys, *argv, "--out", str(out))
    if rc == 2 and "hold objects" in err:  # declared unstorable: refused before it runs
        assert len(err.strip().splitlines()) == 1 and not out.exists()
        rc, stdout, err = _run(capsys, *argv)
        assert rc == 0, err
        assert stdout.strip().endswith("not stored (give --out FILE.csv to keep them and resume)")
        return
    assert rc == 0, err
    last = stdout.strip().splitlines()[-1]
    assert last.startswith("wrote ") and last.endswith(f" to {out} (0 resumed)"), last
    n = int(last.split()[1])
    assert "e+" not in stdout and "e-0" not in stdout  # plain numbers
    rc, again, err = _run(capsys, *argv, "--out", str(out))
    assert rc == 0, err
    assert again.strip().splitlines()[-1] == f"wrote {last.split()[1]} {last.split()[2]} to " \
                                              f"{out} ({n} resumed)"


def test_every_listed_trial_is_in_the_test_and_the_trials_match_the_modules():
    assert set(SMALL) == set(LISTED)
    for name, (module, trials) in EXPERIMENTS.items():
        mod = importlib.import_module(module)
        assert tuple(mod.TRIALS) == trials, name
        assert all(callable(f) for f in mod.TRIALS.values())
        assert callable(mod.default_config)


def test_the_summary_compares_methods_and_shows_bools_as_rates(capsys, monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)
    rc, out, err = _run(capsys, "kluge", "--trial", "tc1", "--seeds", "2", "--workers", "1",
                        *SMALL[("kluge", "tc1")])
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0] == "2 seeds, 4 rows; compared by method"
    assert lines[1].split() == ["method=flow", "method=greedy"]
    assert lines[2].split() == ["rows", "2", "2"]
    rc, out, err = _run(capsys, "porta", "--seeds", "1", "--workers", "1",
                        *SMALL[("porta", "trial")])
    assert rc == 0, err
    assert any(line.startswith("success (rate)") and line.rstrip().endswith("%")
               for line in out.splitlines())
    assert "policy=entropy" in out.splitlines()[0]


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


def test_set_changes_the_config(capsys, monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)
    rc, out, err = _run(capsys, "humanoid", "--trial", "pnp", "--seeds", "1", "--workers", "1",
                        "--set", "sigmas=(0.0, 2.0)")
    assert rc == 0, err
    assert out.splitlines()[0].startswith("1 seed, 2 rows; compared by sigma_px")
    assert out.splitlines()[1].split() == ["sigma_px=0", "sigma_px=2"]
