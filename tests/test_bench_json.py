"""Benchmark results as data: JSON writer and comparison against a stored run (fake rows)."""

import json

import pytest

from repro import bench
from repro.bench import BenchRow


def _rows(ratio_b=5.0):
    return [BenchRow("a", 1e-3, target_s=2e-3),
            BenchRow("b", 1e-3, "b0", ratio_b * 1e-3, target_ratio=10.0),
            BenchRow("c", 2e-3, "c0", 4e-3)]


def test_write_json_has_every_row_and_the_machine(tmp_path):
    path = bench.write_json(_rows(), tmp_path / "sub" / "bench.json")
    doc = json.loads(path.read_text())
    assert [r["name"] for r in doc["rows"]] == ["a", "b", "c"]
    b = doc["rows"][1]
    assert b["baseline"] == "b0" and b["ratio"] == pytest.approx(5.0)
    assert b["target_ratio"] == 10.0 and b["met"] is False
    assert doc["rows"][0]["met"] is True and doc["rows"][2]["met"] is None
    m = doc["machine"]
    assert m["cores"] >= 1 and m["numpy"] and m["cpu"] and isinstance(m["blas"], list)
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
    text = bench.comparison_table(list(ch.values()))
    assert text.count("FELL") == 1 and "-32%" in text and "new" in text


def test_compare_and_read_reject_bad_input(tmp_path):
    with pytest.raises(ValueError, match="drop"):
        bench.compare([], [], drop=1.5)
    bad = tmp_path / "x.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="x.json"):
        bench.read_json(bad)


def test_cli_writes_json_and_compares(tmp_path, monkeypatch, capsys):
    from repro import cli

    calls = iter([_rows(5.0), _rows(3.0)])
    monkeypatch.setattr(bench, "run", lambda names=None: next(calls))
    out = tmp_path / "bench.json"
    assert cli.main(["bench", "--json", str(out), "--compare", str(out)]) == 0
    assert "nothing to compare" in capsys.readouterr().out
    assert cli.main(["bench", "--json", str(out), "--compare", str(out)]) == 0
    text = capsys.readouterr().out
    assert "1 ratio(s) fell by more than 30%: b" in text
    assert json.loads(out.read_text())["rows"][1]["ratio"] == pytest.approx(3.0)
