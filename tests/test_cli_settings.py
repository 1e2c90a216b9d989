"""``repro run`` arguments under hostile input: every ``--set`` of the wrong type, every
out-of-range number and every unusable ``--out`` is one line and exit status 2, before any
trial runs; ``--show-config`` lists every field."""

import dataclasses
import os
import typing

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro.cli import main
from repro.cli.settings import (
    SettingError,
    describe_fields,
    docstring_attributes,
    parse_setting,
    with_settings,
)
from repro.experiments import EXPERIMENTS, config_type, trial_and_config

LISTED = [(name, trial) for name, (_, trials) in EXPERIMENTS.items() for trial in trials]
CONFIGS = {}  # one trial per config class (its class read off the factory: no config is built)
for _name, _trial in LISTED:
    CONFIGS.setdefault(config_type(_name, _trial).__name__, (_name, _trial))


def _fields(config, prefix=""):
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        if dataclasses.is_dataclass(v):
            yield from _fields(v, f"{prefix}{f.name}.")
        else:
            yield prefix + f.name, hints[f.name], v


FIELDS = [(name, trial, key, hint, default)
          for name, trial in CONFIGS.values()
          for key, hint, default in _fields(trial_and_config(name, trial)[1])]


def _main(capsys, *argv):
    rc = main(["run", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


def one_line_exit_2(capsys, *argv, match=()):
    rc, out, err = _main(capsys, *argv)
    assert rc == 2, (argv, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and ".results" not in err
    for m in ([match] if isinstance(match, str) else match):
        assert m in lines[0], (m, lines[0])
    return lines[0]


def _wrong(hint, default):
    """Values of the wrong type for a field of type ``hint`` (default ``default``)."""
    if hint is bool:
        return st.sampled_from(["yes", "no", "1", "0", "on", "tru", "", "None", "2", "[]"]) | \
            st.text(max_size=8).filter(lambda s: s.strip().lower() not in ("true", "false"))
    if hint is int:
        bad = st.sampled_from(["2.5", "1e3", "abc", "", "None", "[1]", "0x", "1_0x",
                               str(2 ** 64), str(-(2 ** 64)), "9" * 5000, "nan", "inf"])
        if isinstance(default, int) and default >= 0:
            bad = bad | st.integers(max_value=-1).map(str)
        return bad
    if hint is float:
        return st.sampled_from(["nan", "inf", "-inf", "1e400", "-1e999", "NaN", "abc", "",
                                "None", "[1.0]", "9" * 400, "(1,)", "True"])
    if hint is tuple and isinstance(default, tuple) and default:
        return st.sampled_from(["3", "abc", "None", "{1: 2}", "(1, 'x', None)", "((1,),)"])
    return st.nothing()


CHECKED = [(n, t, k, h, d) for n, t, k, h, d in FIELDS if h in (bool, int, float) or (
    h is tuple and isinstance(d, tuple) and d and not all(isinstance(x, str) for x in d))]


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.data())
def test_any_set_value_of_the_wrong_type_is_one_line_and_exit_2(capsys, data):
    name, trial, key, hint, default = data.draw(st.sampled_from(CHECKED))
    value = data.draw(_wrong(hint, default))
    line = one_line_exit_2(capsys, name, "--trial", trial, "--set", f"{key}={value}",
                           "--seeds", "1")
    field = key.rsplit(".", 1)[-1]
    assert f".{field} is " in line  # names the field and its type
    assert hint.__name__ in line or "tuple" in line


def _text(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if hasattr(v, "item"):
        v = v.item()
    return repr(v) if not isinstance(v, str) else v


@pytest.mark.parametrize("name, trial, key, hint, default",
                         [pytest.param(*f, id=f"{f[0]}-{f[2]}") for f in FIELDS])
def test_every_default_read_back_from_its_text_is_the_default(name, trial, key, hint,
                                                              default):
    config = trial_and_config(name, trial)[1]
    assert with_settings(config, [f"{key}={_text(default)}"]) == config


@pytest.mark.parametrize("setting, match", [
    ("n_particles=abc", "PortaConfig.n_particles is an int >= 0; not a whole number"),
    ("n_particles=2.5", "PortaConfig.n_particles is an int >= 0; not a whole number"),
    ("n_images=-3", "a count, so not negative"),
    ("desk_changed=yes", "PortaConfig.desk_changed is a bool; only true or false"),
    ("desk_changed=1", "only true or false"),
    ("sigma_xy=1e400", "PortaConfig.sigma_xy is a float; not a finite number"),
    ("sigma_xy=nan", "not a finite number"),
    ("sigma_xy=" + "9" * 400, "too large for a float"),
    ("initial_pan_deg=(1, 'a')", "element 1 ('a'): not a number"),
    ("initial_pan_deg=5", "not a tuple"),
    ("policy=greedy", "policy must be one of"),  # the config's own check, one line
    ("nofield=1", "PortaConfig has no field 'nofield'"),
    ("n_particles", "expected key=value"),
    ("=3", "expected key=value"),
    ("world.x=1", "no group of fields 'world'"),
])
def test_bad_set_is_one_line_naming_the_field_and_its_type(setting, match, capsys):
    one_line_exit_2(capsys, "porta", "--set", setting, match=match)


def test_nested_fields_are_set_with_a_dotted_key(capsys):
    _, cfg = trial_and_config("kluge", "tc1")
    new = with_settings(cfg, ["vo.v_max=1.5", "n_people=3", "guide=false",
                              "methods=('flow',)"])
    assert (new.vo.v_max, new.n_people, new.guide, new.methods) == (1.5, 3, False, ("flow",))
    assert new.vo.a_max == cfg.vo.a_max
    one_line_exit_2(capsys, "kluge", "--set", "vo=3", match="set one of them: vo.v_max")
    one_line_exit_2(capsys, "kluge", "--set", "vo.n_grid=-1", match="VOParams.n_grid")


def test_metadata_bounds_and_optional_fields():
    @dataclasses.dataclass(frozen=True)
    class C:
        """A config.

        Attributes
        ----------
        k : int
            Something counted, at most 5.
        x, y : coordinates (m).
        t : tuple | None
        """

        k: int = dataclasses.field(default=1, metadata={"min": 1, "max": 5})
        x: float = 0.0
        y: float = 0.0
        t: tuple | None = None
        s: str = "a"

    with pytest.raises(SettingError, match=r"C.k is an int; outside \[1, 5\]"):
        parse_setting(C(), "k", "9")
    assert parse_setting(C(), "t", "none") is None
    assert parse_setting(C(), "t", "(1, 2)") == (1, 2)
    assert parse_setting(C(), "s", "123") == "123"
    assert parse_setting(C(), "s", "'quoted'") == "quoted"
    docs = docstring_attributes(C)
    assert docs == {"k": "Something counted, at most 5.", "x": "coordinates (m).",
                    "y": "coordinates (m).", "t": "tuple | None"}
    rows = {r[0]: r for r in describe_fields(C())}
    assert rows["k"][1:] == ("int >= 0", "1", "Something counted, at most 5.")
    assert rows["s"][3] == "(str)"  # no description: the type


@pytest.mark.parametrize("args, match", [
    (["--seeds", "0"], "--seeds 0: must be in [1, 10000]"),
    (["--seeds", "-4"], "--seeds -4: must be in [1, 10000]"),
    (["--seeds", "10001"], "at most 10000 seeds"),
    (["--seeds", "9" * 30], "must be in [1, 10000]"),
    (["--seeds", "abc"], "--seeds 'abc': not a whole number"),
    (["--seeds", "2.5"], "not a whole number"),
    (["--root-seed", "-1"], "--root-seed -1: must be in [0, "),
    (["--root-seed", str(2 ** 64)], "--root-seed"),
    (["--workers", "0"], "--workers 0: must be in [1, 256]"),
    (["--workers", "100000"], "--workers"),
    (["--lock-timeout", "nan"], "--lock-timeout nan"),
    (["--lock-timeout", "-1"], "--lock-timeout -1"),
    (["--lock-timeout", "inf"], "--lock-timeout inf"),
])
def test_bad_numbers_are_one_line(args, match, capsys):
    one_line_exit_2(capsys, "porta", *args, match=match)


def _fifo(p):
    os.mkfifo(p)
    return p


@pytest.mark.parametrize("make, match", [
    (lambda d: (d / "f.txt").write_text("x") and d / "f.txt" / "x.csv", "is a file"),
    (lambda d: (d / "x.csv").mkdir() or d / "x.csv", "is a directory"),
    (lambda d: _fifo(d / "x.csv"), "is a FIFO"),
    (lambda d: d / ("a" * 300 + ".csv"), "name too long"),
    (lambda d: (d / ".x.csv.lock").mkdir() or d / "x.csv", "lock file"),
    (lambda d: d / "x.txt", "must be a .csv file"),
])
def test_an_unusable_out_is_one_line_naming_it(make, match, capsys, tmp_path):
    out = make(tmp_path)
    line = one_line_exit_2(capsys, "porta", "--seeds", "1", "--out", str(out), match=match)
    assert str(out)[:60] in line


def test_a_failed_trial_names_no_internal_file(capsys, tmp_path, monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)
    rc, out, err = _main(capsys, "humanoid", "--trial", "open_loop", "--seeds", "1",
                         "--workers", "1", "--set", "task=nope")  # the trial refuses it
    errors = [line for line in err.splitlines() if line.startswith("error: ")]
    assert rc == 1 and len(errors) == 1 and "Traceback" not in err  # (and the progress bar)
    assert ".results" not in err and "1 of 1 trials" in errors[0]
    assert "0 trials finished" in errors[0]


@pytest.mark.parametrize("name, trial", [pytest.param(n, t, id=f"{n}-{t}") for n, t in LISTED])
def test_show_config_lists_every_field_with_type_default_and_description(name, trial, capsys):
    rc, out, err = _main(capsys, name, "--trial", trial, "--show-config")
    assert rc == 0, err
    lines = out.splitlines()
    config = trial_and_config(name, trial)[1]
    assert type(config) is config_type(name, trial)
    assert lines[0].startswith(f"{name} --trial {trial}: {type(config).__qualname__}")
    listed = {line.split()[0]: line for line in lines[2:]}
    for key, _hint, _ in _fields(config):
        assert key in listed, key
        assert len(listed[key].split()) >= 4  # field, type, default, description
