"""Source of the HTML book (``make book``): the executed notebooks and generated pages.

``python -m repro.book SRC`` lays out a Sphinx source directory ``SRC`` (under ``build/``):
the hand-written pages of ``book/``, copies of the executed ``notebooks/*.ipynb`` (their
stored outputs are shown; nothing is executed), the figures, and four pages generated from
the repository's data: the reproduction table (``data/reference/claims.csv`` through
:func:`repro.claims.claims_markdown`), the gallery and the papers' references (both from the
registry, :mod:`repro.registry`) and, when ``results/bench.json`` exists, the benchmarks. The
landing page's chapter table comes from the registry too.

Item IDs in the table, the gallery and the benchmarks page link to the chapter section whose
heading carries the ID (:func:`item_sections`, with the anchors MyST gives headings);
``repro.bookcheck``, run by ``make book`` after Sphinx, fails on a link whose anchor is
missing. Each chapter's folded first code cell gets a note naming what it imports
(:func:`setup_note`).
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from repro import paths, registry
from repro.book.copies import (  # noqa: F401  (the package's public names)
    WIDGET_VIEW,
    book_copy,
    breakable_headers,
    setup_note,
    with_setup_note,
    without_widgets,
)
from repro.book.pages import (  # noqa: F401
    BENCH_LEGEND,
    SCREEN_PX_PER_INCH,
    WIDE_PAGE,
    bench_page,
    chapter_table,
    display_width,
    gallery_entries,
    gallery_page,
    html_table,
    load_papers,
    papers_page,
    reference,
    table_page,
    verdict_html,
)
from repro.book.sections import (  # noqa: F401
    HEADING_ANCHORS,
    Section,
    item_section,
    item_sections,
    later_section,
    notebook_sections,
    read_sections,
    section_link,
)

NOTEBOOK_GLOB = "[0-9][0-9]_*.ipynb"
TOC_MARKER = "<!-- chapters -->"  # in book/index.md, replaced by the page names
CHAPTERS_MARKER = "<!-- chapter-table -->"  # in book/index.md, replaced by the chapter table


def build_source(dest: Path, root: Path | None = None) -> list[str]:
    """Lay out the book's Sphinx source in ``dest`` (emptied first); return the page names."""
    root = paths.require_checkout("the book", "book", "notebooks", "figures", "data/reference") \
        if root is None else root
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(root / "book", dest)
    notebooks = sorted((root / "notebooks").glob(NOTEBOOK_GLOB))
    if not notebooks:
        raise ValueError(f"no executed notebooks {NOTEBOOK_GLOB} in {root / 'notebooks'}")
    (dest / "notebooks").mkdir()
    for nb in notebooks:  # as in the repository, so that their ../figures/ links resolve
        (dest / "notebooks" / nb.name).write_text(book_copy(nb.read_text("utf-8")),
                                                  encoding="utf-8")
    shutil.copytree(root / "figures", dest / "figures")
    from repro.claims import load_claims

    claims_csv = root / "data" / "reference" / "claims.csv"
    table = load_claims(claims_csv)
    links = item_sections(dest / "notebooks", [*table["item"], *(i.id for i in registry.items())])
    if "P-C2" in links:  # the section that explains the exact entropy benchmarks' misses
        links["P-C2 why"] = later_section(dest / "notebooks", links["P-C2"], "why")
    pages = {
        "table": table_page(claims_csv, links, root / "figures"),
        "gallery": gallery_page(gallery_entries(), root / "figures",
                                dict(zip(table["item"], table["verdict"], strict=True)), links),
        "papers": papers_page(load_papers()),
    }
    bench = bench_page(root / "results" / "bench.json", links)
    if bench is not None:
        pages["benchmarks"] = bench
    for name, text in pages.items():
        (dest / f"{name}.md").write_text(text, encoding="utf-8")
    toc = [f"notebooks/{nb.stem}" for nb in notebooks] + list(pages)
    index = dest / "index.md"
    text = index.read_text(encoding="utf-8")
    if TOC_MARKER not in text:
        raise ValueError(f"{root / 'book' / 'index.md'}: no {TOC_MARKER} line for the chapters")
    if CHAPTERS_MARKER not in text:
        raise ValueError(f"{root / 'book' / 'index.md'}: no {CHAPTERS_MARKER} line for the "
                         "chapter table")
    text = text.replace(CHAPTERS_MARKER, chapter_table())
    index.write_text(text.replace(TOC_MARKER, "\n".join(toc)), encoding="utf-8")
    return toc


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m repro.book SRC_DIR", file=sys.stderr)
        return 2
    try:
        toc = build_source(Path(args[0]))
    except (ValueError, paths.CheckoutRequiredError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"book source in {args[0]}: {len(toc)} pages")
    return 0
