"""Benchmark results as data (fake rows): interleaved timing, the JSON writer with the machine's
description, comparison against a stored run of the same CPU, falls confirmed by a second
measurement, and the command line printing each row as it finishes."""

import json

import pytest

from repro import bench
from repro.bench import BenchRow


def _rows(ratio_b=5.0, ratio_c=2.0):
    return [BenchRow("a", 1e-3, target_s=2e-3, module="m1"),
            BenchRow("b", 1e-3, "b0", ratio_b * 1e-3, target_ratio=10.0, module="m1"),
            BenchRow("c", 2e-3, "c0", ratio_c * 2e-3, module="m2")]


def test_measure_alternates_the_call_and_its_baseline():
    seen = []
    t, b = bench.measure(lambda: seen.append("f"), lambda: seen.append("b"), rounds=4,
                         min_time=0.0, baseline_rounds=2)
    # two warm-up / calibration calls each, then rounds: f b f b f f
    assert "".join(seen) == "ffbb" + "fbfbff"
    assert (t.rounds, b.rounds, t.calls, b.calls) == (4, 2, 1, 1)
    assert 0 <= t.cpu and t.wall_min <= t.wall
    t, none = bench.measure(lambda: None, rounds=2, min_time=0.0)
    assert none is None and t.rounds == 2
    with pytest.raises(ValueError, match="rounds"):
        bench.measure(lambda: None, rounds=0)


def test_timed_row_reports_cpu_or_wall_and_the_ratio():
    r = bench.timed_row("x", lambda: sum(range(100)), "slower", lambda: sum(range(5000)),
                        rounds=3, min_time=0.001, target_s=1.0)
    assert r.clock == "cpu" and r.baseline == "slower" and r.ratio > 1 and r.met
    assert r.wall_s is not None and r.baseline_wall_s is not None
    w = bench.timed_row("x", lambda: None, threads=True, rounds=2, min_time=0.0)
    assert w.clock == "wall" and w.baseline is None and w.ratio is None
    assert "(wall)" in bench.table_line(w) and "(wall)" not in bench.table_line(r)


def test_write_json_has_every_row_and_the_machine(tmp_path):
    path = bench.write_json(_rows(), tmp_path / "sub" / "bench.json")
    doc = json.loads(path.read_text())
    assert [r["name"] for r in doc["rows"]] == ["a", "b", "c"]
    b = doc["rows"][1]
    assert b["baseline"] == "b0" and b["ratio"] == pytest.approx(5.0) and b["module"] == "m1"
    assert b["target_ratio"] == 10.0 and b["met"] is False and b["clock"] == "cpu"
    assert doc["rows"][0]["met"] is True and doc["rows"][2]["met"] is None
    m = doc["machine"]
    assert m["cores"] >= 1 and m["numpy"] and m["cpu"] and isinstance(m["blas"], list)
    assert m["kernel"] and m["numba"] and isinstance(m["cpu_flags"], list)
    assert m["cpu_family"] and m["cpu_model"] and bench.cpu_key(m) is not None
    assert list(tmp_path.joinpath("sub").iterdir()) == [path]  # no temporary left behind


def test_write_json_is_atomic_on_failure(tmp_path):
    path = tmp_path / "bench.json"
    bench.write_json(_rows(), path, machine={"cores": 1})
    before = path.read_text()
    with pytest.raises(TypeError):
        bench.write_json(_rows(), path, machine={"bad": object()})
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["bench.json"]


def test_compare_flags_ratios_that_fell_by_more_than_30_percent():
    old = bench.rows_to_dicts(_rows(ratio_b=5.0))
    new = bench.rows_to_dicts(_rows(ratio_b=3.4))  # -32 %
    new[2]["ratio"] = 1.5  # -25 %: not flagged
    new.append({"name": "d", "baseline": "d0", "ratio": 2.0})  # not in the stored run
    ch = {c["name"]: c for c in bench.compare(new, old)}
    assert set(ch) == {"b", "c", "d"}  # rows without a ratio are not compared
    assert ch["b"]["flag"] and ch["b"]["change"] == pytest.approx(-0.32)
    assert not ch["c"]["flag"] and ch["c"]["change"] == pytest.approx(-0.25)
    assert ch["d"]["old"] is None and not ch["d"]["flag"]


def test_a_fall_counts_only_when_it_repeats():
    old = bench.rows_to_dicts(_rows(ratio_b=5.0, ratio_c=4.0))
    first = bench.compare(bench.rows_to_dicts(_rows(ratio_b=3.0, ratio_c=2.0)), old)
    assert {c["name"] for c in first if c["flag"]} == {"b", "c"}
    asked = []

    def remeasure(modules):
        asked.append(modules)
        return _rows(ratio_b=3.1, ratio_c=3.9)  # b falls again, c does not

    got = {c["name"]: c for c in bench.confirm_falls(first, old, remeasure)}
    assert asked == [["m1", "m2"]]
    assert got["b"]["flag"] and not got["b"]["once"] and got["b"]["second"] == pytest.approx(3.1)
    assert not got["c"]["flag"] and got["c"]["once"]
    text = bench.comparison_table(list(got.values()))
    assert text.count("FELL") == 1 and "fell once (again: 3.9x)" in text
    unchanged = bench.confirm_falls(bench.compare(bench.rows_to_dicts(_rows(5.0, 4.0)), old), old,
                                    lambda m: pytest.fail("nothing to measure again"))
    assert not any(c["flag"] or c["once"] for c in unchanged)


def test_cpu_key_needs_family_and_model():
    assert bench.cpu_key({"cpu": "AMD EPYC"}) is None  # an older run: cannot be matched
    assert bench.cpu_key({"cpu": "X", "cpu_family": "26", "cpu_model": 2}) == ("X", "26", "2")


def test_compare_and_read_reject_bad_input(tmp_path):
    with pytest.raises(ValueError, match="drop"):
        bench.compare([], [], drop=1.5)
    bad = tmp_path / "x.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="x.json"):
        bench.read_json(bad)


def test_cli_prints_rows_writes_json_and_compares(tmp_path, monkeypatch, capsys):
    from repro import cli

    runs = iter([_rows(5.0), _rows(3.0), _rows(3.0), _rows(5.0)])
    monkeypatch.setattr(bench, "iter_rows", lambda names=None: iter(next(runs)))
    monkeypatch.setattr(bench, "run", lambda names=None: _rows(3.2))  # the second measurement
    out = tmp_path / "bench.json"
    assert cli.main(["bench", "--json", str(out), "--compare", str(out)]) == 0
    text = capsys.readouterr().out
    assert "nothing to compare" in text and text.index("| a |") < text.index("wrote")
    assert cli.main(["bench", "--json", str(out), "--compare", str(out)]) == 0
    text = capsys.readouterr().out
    assert "measuring their modules again" in text
    assert "1 ratio(s) fell by more than 30% in two measurements: b" in text
    assert json.loads(out.read_text())["rows"][1]["ratio"] == pytest.approx(3.0)
    # a stored run from another CPU is not compared
    doc = json.loads(out.read_text())
    doc["machine"]["cpu_model"] = "999"
    out.write_text(json.dumps(doc))
    assert cli.main(["bench", "--compare", str(out)]) == 0
    assert "from another CPU" in capsys.readouterr().out
    doc["machine"] = {"cpu": "AMD EPYC"}
    out.write_text(json.dumps(doc))
    assert cli.main(["bench", "--compare", str(out)]) == 0
    assert "does not record its CPU family and model" in capsys.readouterr().out
