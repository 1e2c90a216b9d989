"""The HTML book's generated pages (repro.book); the Sphinx build itself runs in ``make book``."""

import json

import pytest

from repro import book
from repro.paths import ROOT


def test_every_paper_has_a_full_reference():
    from repro import registry

    papers = book.load_papers()
    assert list(papers) == [p.letter for p in registry.papers() if p.is_paper]
    for letter, p in papers.items():
        assert all(str(getattr(p, k)).strip() for k in ("authors", "title", "venue", "year"))
        assert 1990 < int(p.year) < 2030
        assert (ROOT / "notebooks" / f"{p.notebook}.ipynb").is_file(), letter
        assert p.title in book.papers_page(papers)


def test_gallery_lists_existing_figures_once_each_with_verdict_and_link():
    entries = book.gallery_entries()
    items = [g["item"] for g in entries if not g["kind"]]
    assert len(items) == len(set(items)) and "P-C1" in items
    sec = book.Section(2, "P-C1 · Success ratio", "p-c1--success-ratio",
                       "P-C1 · Success ratio $r$")
    page = book.gallery_page(entries, ROOT / "figures", {"P-C1": "not reproduced"},
                             {"P-C1": ("03_entropy_action_selection", sec)})
    for g in entries:
        assert f"figures/{g['figure']}" in page and g["paper"] in page
    assert ("**Verdict:** not reproduced · **In chapter 03:** [P-C1 · Success ratio $r$]"
            "(notebooks/03_entropy_action_selection.ipynb#p-c1--success-ratio)") in page
    animated = [g["item"] for g in entries if g["kind"] and g["item"] in items]
    for item in animated:  # an item's figure entry links to its animation's entry
        assert f"(#{item.lower().replace('/', '')}-animation)" in page


def test_notebook_sections_give_mysts_anchors():
    md = ("# 02 · Title\n\n## K-F1 · Eigenimages and $q$\n\ntext\n\n"
          "## The sensor model $p(o|s)$ (not in the paper)\n\n### M-F5/F6 · Counts\n\n"
          "#### Too deep\n\n```\n## not a heading\n```\n")
    nb = {"cells": [{"cell_type": "markdown", "source": md},
                    {"cell_type": "code", "source": "## a comment"},
                    {"cell_type": "markdown", "source": ["## K-F1 · Eigenimages and $q$"]}]}
    secs = book.notebook_sections(nb)
    assert [s.slug for s in secs] == [
        "02--title", "k-f1--eigenimages-and-", "the-sensor-model--not-in-the-paper",
        "m-f5f6--counts", "k-f1--eigenimages-and--1"]
    assert secs[1].markdown == "K-F1 · Eigenimages and $q$"
    assert book.item_section("K-F1", secs) is secs[1]
    assert book.item_section("M-F5/F6", secs).slug == "m-f5f6--counts"
    assert book.item_section("M-F5", secs) is None  # M-F5/F6 is another ID
    assert book.item_section("K-F1-sim", secs) is secs[1]  # the item it extends
    part = [book.Section(2, "Part 2 · Walking (H-WPG, H-F1)", "part-2")]
    assert book.item_section("H-F1", part) is part[0]


def test_the_anchor_depth_is_the_one_sphinx_is_configured_with():
    conf = (ROOT / "book" / "conf.py").read_text("utf-8")
    assert f"myst_heading_anchors = {book.HEADING_ANCHORS}" in conf


def test_setup_note_names_aliases_imports_and_settings():
    src = ("%matplotlib inline\nimport os\nimport numpy as np\n"
           "from repro.experiments import martin as M\n"
           "from repro.reference import check, record\nWORLDS = 1\ncfg = M.x()\ncfg\n")
    note = book.setup_note(src)
    assert note.startswith("**Set-up.**")
    for part in ("`np` (numpy)", "`M` (repro.experiments.martin)", "the modules `os`",
                 "2 names under their own names from repro.reference", "sets `WORLDS`, `cfg`"):
        assert part in note
    assert book.setup_note("x = 1\n") is None and book.setup_note("def (") is None


def test_setup_note_goes_before_a_folded_first_code_cell_only():
    def nb(tags):
        return {"cells": [{"cell_type": "markdown", "source": "# T"},
                          {"cell_type": "code", "metadata": {"tags": tags},
                           "source": "import numpy as np\n", "outputs": []},
                          {"cell_type": "code", "metadata": {}, "source": "import os"}]}
    folded = book.with_setup_note(nb(["hide-input"]))["cells"]
    assert [c["cell_type"] for c in folded] == ["markdown", "markdown", "code", "code"]
    assert "`np` (numpy)" in folded[1]["source"]
    assert len(book.with_setup_note(nb([]))["cells"]) == 3  # visible imports need no note


def test_every_chapter_gets_its_set_up_note():
    for path in sorted((ROOT / "notebooks").glob(book.NOTEBOOK_GLOB)):
        cells = json.loads(book.book_copy(path.read_text("utf-8")))["cells"]
        first = next(k for k, c in enumerate(cells) if c["cell_type"] == "code")
        tags = cells[first].get("metadata", {}).get("tags", [])
        if "hide-input" in tags:
            assert cells[first - 1]["source"].startswith("**Set-up.**"), path.name


def test_gallery_refuses_a_missing_figure(tmp_path):
    entries = [{"item": "X-F1", "figure": "X-F1_none.png", "paper": "nothing"}]
    with pytest.raises(ValueError, match="X-F1"):
        book.gallery_page(entries, tmp_path)


def test_table_page_has_every_row_its_details_and_links():
    from repro.claims import load_claims, summary_line

    csv = ROOT / "data" / "reference" / "claims.csv"
    df = load_claims(csv)
    sec = book.Section(2, "P-C1 · Success ratio", "p-c1--success-ratio")
    links = {"P-C1": ("03_entropy_action_selection", sec)}
    page = book.table_page(csv, links, ROOT / "figures")
    assert summary_line(df) in page
    assert page.count('<tr class="repro-main">') == len(df)
    assert page.count('<tr class="repro-details">') == len(df)  # every row has a criterion
    assert page.count("<a href=") == 1
    assert '<a href="notebooks/03_entropy_action_selection.html#p-c1--success-ratio">P-C1</a>' \
        in page
    for letter in (p.letter for p in book.load_papers().values()):
        if (ROOT / "figures" / f"{letter}-robustness.png").is_file():
            assert f"figures/{letter}-robustness.png" in page


def test_html_table_escapes_nothing_twice_and_drops_empty_details():
    html = book.html_table(["a", "b"], [(["x", "<b>y</b>"], [("note", ""), ("why", "z")])],
                           "t")
    assert "<td><b>y</b></td>" in html and "note" not in html and 'colspan="2"' in html
    assert "\n\n" not in html  # one raw HTML block for MyST


def test_bench_page_is_skipped_without_results_and_renders_rows(tmp_path):
    assert book.bench_page(tmp_path / "bench.json") is None
    rows = [{"name": "fast thing", "seconds": 0.001, "baseline": "slow thing",
             "baseline_seconds": 0.1}]
    rows[0]["ratio"] = 100.0  # stored derived fields are recomputed, not read
    (tmp_path / "bench.json").write_text(json.dumps({"created": "today", "rows": rows}))
    page = book.bench_page(tmp_path / "bench.json")
    assert "<td>fast thing</td><td>1.00 ms</td>" in page and "100.0x" in page and "today" in page
    assert "miss their target" not in page
    (tmp_path / "bench.json").write_text(json.dumps(rows))
    with pytest.raises(ValueError, match="bench.json"):
        book.bench_page(tmp_path / "bench.json")


def test_bench_page_lists_rows_that_miss_their_target_and_links_the_reason(tmp_path):
    rows = [{"name": "H(u) exact, 150 particles", "seconds": 0.003, "target_s": 0.001},
            {"name": "literal", "seconds": 6.0, "target_s": 0.2, "note": "paper: < 0.2 s"},
            {"name": "met", "seconds": 0.001, "target_s": 0.01}]
    (tmp_path / "bench.json").write_text(json.dumps({"created": "today", "rows": rows}))
    why = ("03_entropy_action_selection", book.Section(2, "P-C2 · Why", "p-c2--why"))
    page = book.bench_page(tmp_path / "bench.json", {"P-C2 why": why})
    assert "2 of 3 rows miss their target" in page
    assert "- H(u) exact, 150 particles: 3.00 ms against 1.00 ms (our budget)" in page
    assert "- literal: 6.00 s against 200.00 ms (paper: < 0.2 s)" in page
    assert "(notebooks/03_entropy_action_selection.ipynb#p-c2--why)" in page
    assert page.count('class="repro-met-no"') == 2 and page.count('class="repro-met-yes"') == 1


def test_build_source_lays_out_every_notebook_and_page(tmp_path):
    dest = tmp_path / "src"
    toc = book.build_source(dest, ROOT)
    notebooks = sorted(f"notebooks/{p.stem}" for p in (ROOT / "notebooks").glob(book.NOTEBOOK_GLOB))
    assert toc[:len(notebooks)] == notebooks and {"table", "gallery", "papers"} <= set(toc)
    index = (dest / "index.md").read_text("utf-8")
    assert book.TOC_MARKER not in index and "\n".join(toc) in index
    assert all((dest / f"{name}.ipynb").is_file() or (dest / f"{name}.md").is_file()
               for name in toc)
    assert ("benchmarks" in toc) == (ROOT / "results" / "bench.json").is_file()


def test_without_widgets_drops_state_and_views_but_keeps_other_outputs():
    widget = {"output_type": "display_data", "metadata": {},
              "data": {book.WIDGET_VIEW: {"model_id": "x"}, "text/plain": "HBox(children=())"}}
    text = {"output_type": "stream", "name": "stderr", "text": "100%|##| 2/2\n"}
    image = {"output_type": "display_data", "metadata": {},
             "data": {"image/png": "AAAA", "text/plain": "<Figure>"}}
    nb = {"metadata": {"widgets": {"state": {}}}, "nbformat": 4, "nbformat_minor": 5,
          "cells": [{"cell_type": "code", "source": "", "metadata": {}, "execution_count": 1,
                     "outputs": [widget, text, image]}]}
    out = json.loads(book.without_widgets(json.dumps(nb)))
    assert "widgets" not in out["metadata"]
    assert out["cells"][0]["outputs"] == [text, image]


def test_dataframe_headers_break_after_underscores_only():
    html = ('<table border="1" class="dataframe"><thead><tr><th></th>'
            '<th>contact_events_toward</th><th>item</th></tr></thead>'
            '<tbody><tr><th>0</th><td>a_b</td></tr></tbody></table>')
    out = book.breakable_headers(html)
    assert "<th>contact_<wbr>events_<wbr>toward</th>" in out and "<th>item</th>" in out
    assert "<td>a_b</td>" in out  # cells keep their text
    assert book.breakable_headers("<p>x_y</p>") == "<p>x_y</p>"
    nb = {"cells": [{"cell_type": "code", "source": "", "metadata": {}, "execution_count": 1,
                     "outputs": [{"output_type": "execute_result", "metadata": {},
                                  "execution_count": 1,
                                  "data": {"text/html": [html], "text/plain": "df"}}]}]}
    copied = json.loads(book.without_widgets(json.dumps(nb)))
    assert copied["cells"][0]["outputs"][0]["data"]["text/html"] == out


def test_display_width_shows_an_inch_of_figure_at_a_screen_inch(tmp_path):
    import matplotlib.pyplot as plt

    from repro.plotting.common import savefig

    fig = plt.figure(figsize=(4, 1))
    fig.text(0.5, 0.5, "x")
    savefig(fig, "w", dpi=200, directory=tmp_path)
    plt.close(fig)
    from PIL import Image

    Image.new("RGB", (10, 10)).save(tmp_path / "nodpi.png")
    with Image.open(tmp_path / "w.png") as im:  # 200 dpi: half the pixels per inch shown
        assert abs(book.display_width(tmp_path / "w.png") - im.size[0] / 2) <= 1
    assert book.display_width(tmp_path / "nodpi.png") is None
