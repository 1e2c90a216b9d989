"""``repro claims --item ID`` and ``--paper L``: a compact view of some rows of the table."""

from repro.claims import load_claims
from repro.cli import main


def rows():
    return load_claims()


def test_item_shows_one_row_compactly(capsys):
    r = rows().iloc[0]
    assert main(["claims", "--item", r["item"]]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"{r['item']}: {r['verdict']} - {r['claim']}"
    assert out[1] == f"  paper: {r['paper']}" and out[2] == f"  ours: {r['ours']}"
    assert not any(line and not line.startswith("  ") for line in out[1:])  # one block


def test_paper_shows_only_that_papers_rows_in_table_order(capsys):
    df = rows()
    letter = df.iloc[-1]["item"].split("-", 1)[0]
    assert main(["claims", "--paper", letter]) == 0
    heads = [line.split(":", 1)[0] for line in capsys.readouterr().out.splitlines()
             if not line.startswith("  ")]
    assert heads == [i for i in df["item"] if i.startswith(f"{letter}-")]


def test_item_and_paper_together_and_as_markdown(capsys):
    df = rows()
    first, last = df.iloc[0]["item"], df.iloc[-1]["item"]
    assert main(["claims", "--item", first, "--item", last, "--markdown"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("2 rows:")
    assert sum(line.startswith(f"| {i} |") for line in out.splitlines() for i in (first, last)) == 2


def test_unknown_item_or_paper_is_one_error_line(capsys):
    assert main(["claims", "--item", "Z-C9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --item Z-C9: no row 'Z-C9'")
    assert main(["claims", "--paper", "Z"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --paper Z: no paper 'Z'")
