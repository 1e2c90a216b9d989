"""Command line: one clear error line and exit status 2 for bad input."""

import argparse
import contextlib
import io
import json
import subprocess
import sys

import pytest

from repro.cli import build_parser, main


def _run(*args):
    return subprocess.run([sys.executable, "-m", "repro", *args], capture_output=True, text=True)


def test_unknown_benchmark_is_one_line():
    r = _run("bench", "nope")
    assert r.returncode == 2 and "no benchmark module 'nope'" in r.stderr
    assert "Traceback" not in r.stderr


def test_unknown_experiment_is_one_line():
    r = _run("run", "nope")
    assert r.returncode == 2 and "no experiment 'nope'" in r.stderr


def test_claims_prints_markdown():
    r = _run("claims")
    assert r.returncode == 0 and " rows: " in r.stdout.splitlines()[0]
    assert "| item | claim |" in r.stdout and "**reproduced**:" in r.stdout


def test_bench_prints_each_row_of_the_table_as_it_finishes(monkeypatch, capsys):
    """`repro bench NAME` prints the table header, then each row's line (time per call, wall
    time, baseline, ratio) as the module yields it; here a module of two quick rows timed
    by the real measurement (the real modules run in `make bench`)."""
    import importlib

    from repro import bench

    printed = []

    def fake_rows(names=None):
        assert names == ["sensors"]
        for k in range(2):
            printed.append(capsys.readouterr().out)  # what was printed before row k
            yield bench.timed_row(f"row {k}", lambda: None, "slower", lambda: sum(range(999)),
                                  rounds=2, min_time=0.001)

    monkeypatch.setattr(bench, "iter_rows", fake_rows)
    assert main(["bench", "sensors"]) == 0
    out = printed[0] + printed[1] + capsys.readouterr().out
    assert printed[0].startswith("| benchmark | per call | wall (median) |")
    assert "| row 0 |" in printed[1] and "| row 1 |" not in printed[1]  # row 0 came first
    assert out.count("x |") == 2 and "| slower |" in out
    assert callable(importlib.import_module("repro.benchmarks.sensors").rows)


# ---------------------------------------------------------------- repro world check
def _check(*files):
    """``main(["world", "check", ...])`` in-process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["world", "check", *map(str, files)])
    return rc, out.getvalue(), err.getvalue()


def test_world_check_several_files_one_line_each(tmp_path, worlds_dir):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"doors": [{"a": [0, 0], "b": [1, 0], "open": "no"}]}))
    broken = tmp_path / "broken.json"
    broken.write_bytes(b"\xff\xfe{")
    good = sorted(worlds_dir.glob("*.json"))
    rc, out, err = _check(good[0], bad, good[1], broken, tmp_path / "missing.json")
    assert rc == 2
    assert out.splitlines() == [ln for ln in out.splitlines() if ": ok: world " in ln]
    assert [ln.split(": ok:")[0] for ln in out.splitlines()] == [str(good[0]), str(good[1])]
    assert err.splitlines() == [
        f"{bad}: doors[0].open: expected true or false, got string \"no\"",
        f"{broken}: <file>: not UTF-8 text (byte 0xff at line 1 column 1)",
        f"{tmp_path / 'missing.json'}: <file>: cannot read (No such file or directory)",
    ]


def test_world_check_all_shipped_worlds_pass(worlds_dir):
    files = sorted(worlds_dir.glob("*.json"))
    rc, out, err = _check(*files)
    assert rc == 0 and err == "" and len(out.splitlines()) == len(files)


def test_world_check_subprocess_has_no_traceback(tmp_path):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 200_000)
    r = subprocess.run([sys.executable, "-m", "repro", "world", "check", str(deep)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == f"{deep}: <json>: nested too deeply for the JSON parser\n"


def test_world_check_counts_are_pluralised(tmp_path):
    one = tmp_path / "one.json"
    one.write_text(json.dumps({
        "polylines": [{"points": [[0, 0], [4, 0], [4, 4], [0, 4]], "closed": True}],
        "doors": [{"a": [1, 0], "b": [2, 0]}], "lights": [[1, 1]],
        "objects": [{"center": [3, 3], "shape": "circle", "radius": 0.2}],
        "people": [{"start": [1, 2]}], "map_points": [{"points": [[0, 1, 1]]}]}))
    rc, out, err = _check(one)
    assert rc == 0 and err == ""
    assert ("world 'one': 7 surfaces, 1 door, 1 light, 1 object, 1 person, 1 map point, "
            "2 cylinders, dt = 0.05 s") in out
    assert "1 doors" not in out and "1 people" not in out


def test_world_check_warns_but_passes(tmp_path):
    empty = tmp_path / "empty.json"
    empty.write_text("{}")
    outside = tmp_path / "outside.json"
    outside.write_text(json.dumps({
        "polylines": [{"points": [[0, 0], [4, 0], [4, 4], [0, 4]], "closed": True}],
        "people": [{"name": "p", "start": [1, 1], "goals": [[9, 1]]}],
        "meta": {"robot_start": [-3, 2, 0]}}))
    rc, out, err = _check(empty, outside)
    assert rc == 0
    assert f"{empty}: ok: " in out and "(1 warning)" in out and "(3 warnings)" in out
    lines = err.splitlines()
    assert lines[0] == (f"{empty}: walls: warning: no walls: nothing bounds the world, people "
                        "and rays leave it")
    assert lines[1].startswith(f"{outside}: meta.robot_start: warning: the robot start (-3, 2) "
                               "is outside every room")
    assert lines[2].startswith(f"{outside}: people[0].goals[0]: warning: the goal (9, 1) is "
                               "outside every room")
    assert lines[3].startswith(f"{outside}: people[0].goals[0]: warning: unreachable: ")
    assert len(lines) == 4


def test_world_check_caps_the_warnings(tmp_path):
    many = tmp_path / "many.json"
    many.write_text(json.dumps({"walls": [{"a": [0, 0], "b": [1, 0]}],
                                "people": [{"start": [i, 5]} for i in range(31)]}))
    rc, out, err = _check(many)
    assert rc == 0 and "(31 warnings)" in out
    lines = err.splitlines()
    assert len(lines) == 21 and lines[-1] == f"{many}: ...: warning: 11 more warnings not shown"


def test_world_check_needs_a_file():
    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(SystemExit) as exc:
        main(["world", "check"])
    assert exc.value.code == 2 and "usage: repro world check" in err.getvalue()


def test_help_has_program_name_and_no_markup():
    parser = build_parser()
    assert parser.prog == "repro"
    texts = [parser.format_help()]
    stack = [parser]
    while stack:
        p = stack.pop()
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    texts.append(sub.format_help())
                    stack.append(sub)
    assert len(texts) >= 7
    for text in texts:
        assert "`" not in text and "``" not in text and ":func:" not in text, text
        assert text.startswith("usage: repro")


def test_world_check_reports_an_internal_error_in_one_line(tmp_path, monkeypatch):
    import repro.world.lint

    def broken(spec):
        raise ZeroDivisionError("boom\nsecond line")

    monkeypatch.setattr(repro.world.lint, "suspicious", broken)
    path = tmp_path / "w.json"
    path.write_text("{}")
    rc, out, err = _check(path)
    assert rc == 2 and out == ""
    assert err == (f"{path}: <internal>: unexpected ZeroDivisionError while checking (please "
                   "report): boom\\nsecond line\n")


def _main_capture(argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(argv)
    return rc, err.getvalue()


@pytest.mark.parametrize("argv, needs", [
    (["claims"], "data/reference/"), (["claims", "--check"], "data/reference/"),
    (["figures"], "figures/"), (["bench", "sensors"], "data/worlds/"),
    (["run", "kluge"], "data/worlds/"),
])
def test_non_checkout_install_says_where_it_looked(argv, needs, tmp_path, monkeypatch):
    import repro.paths

    monkeypatch.setattr(repro.paths, "ROOT", tmp_path)  # an install without the repository
    rc, err = _main_capture(argv)
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, err
    assert "needs a checkout" in lines[0] and needs in lines[0] and str(tmp_path) in lines[0]


def test_require_checkout_passes_in_the_repository():
    from repro.paths import ROOT, require_checkout

    assert require_checkout("x", "data/reference", "data/worlds", "figures") == ROOT


def test_world_check_of_a_repository_path_outside_a_checkout(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, err = _main_capture(["world", "check", "data/worlds/corridor.json"])
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "checkout" in lines[0] and str(tmp_path) in lines[0]


@pytest.mark.parametrize("seeds, match", [("0", "must be in"), ("10001", "must be in"),
                                          ("2.5", "not a whole number")])
def test_repro_item_seed_count_outside_its_range_is_one_line(seeds, match, capsys):
    assert main(["item", "P-C1", "--seeds", seeds]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: --seeds {seeds}") or err.startswith(f"error: --seeds '{seeds}'")
    assert match in err and "\n" not in err
