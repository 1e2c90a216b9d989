"""The book's generated pages: papers, chapter table, reproduction table, gallery, benchmarks.

The reproduction table and the benchmarks are compact HTML tables (one row of the main
columns, the details on a line under it) that stay readable at 1280 px; item IDs link to their
chapter sections (:mod:`repro.book.sections`).
"""

from __future__ import annotations

from html import escape
from pathlib import Path

from repro import registry
from repro.book.sections import section_link
from repro.registry import Paper


def load_papers() -> dict[str, Paper]:
    """The papers (not the foundation chapter), keyed by letter, from the registry."""
    return {p.letter: p for p in registry.papers() if p.is_paper}


def reference(paper: Paper) -> str:
    """One paper as a sentence: ``authors (year). title. venue.``"""
    return f"{paper.authors} ({paper.year}). *{paper.title}*. {paper.venue}."


def papers_page(papers: dict[str, Paper]) -> str:
    lines = ["# The papers", "",
             f"The {len(papers)} papers reproduced here, by the letter that prefixes their "
             "item IDs.", ""]
    for letter, p in papers.items():
        lines += [f"## {letter}: {p.title}", "", reference(p), "",
                  f"Notebook: [](notebooks/{p.notebook}.ipynb).", ""]
    return "\n".join(lines)


def chapter_table() -> str:
    """The landing page's table of chapters, from the registry."""
    rows = ["| chapter | paper |", "|---|---|"]
    for p in registry.papers():
        rows.append(f"| [{p.notebook[:2]}](notebooks/{p.notebook}.ipynb) | {p.short} |")
    return "\n".join(rows)


WIDE_PAGE = "---\nhtml_theme.sidebar_secondary.remove: true\n---\n\n"


def html_table(head: list[str], rows: list[tuple[list[str], list[tuple[str, str]]]],
               css: str) -> str:
    """A raw HTML table (cells already HTML): one row of ``head`` columns per entry, then a
    row under it spanning them all with its details (``(label, html)`` pairs, empty ones
    left out). Readable at 1280 px where a table of every column is not."""
    lines = [f'<table class="repro-compact {css}">', "<thead><tr>"
             + "".join(f"<th>{escape(h)}</th>" for h in head) + "</tr></thead>", "<tbody>"]
    for cells, details in rows:
        lines.append('<tr class="repro-main">' + "".join(f"<td>{c}</td>" for c in cells)
                     + "</tr>")
        shown = [(k, v) for k, v in details if v]
        if shown:
            lines.append(f'<tr class="repro-details"><td colspan="{len(head)}">' + " ".join(
                f'<span class="repro-field"><span class="repro-label">{escape(k)}</span> '
                f"{v}</span>" for k, v in shown) + "</td></tr>")
    lines += ["</tbody>", "</table>"]
    return "\n".join(lines) + "\n"


def _text(v) -> str:
    return escape(" ".join(str(v).split()))


def verdict_html(verdict: str) -> str:
    css = verdict.replace(" ", "-").replace("/", "")
    return f'<span class="repro-verdict repro-{css}">{escape(verdict)}</span>'


def table_page(claims_csv: Path | None = None, links: dict | None = None,
               figures: Path | None = None) -> str:
    """The reproduction table: a compact row per item (ID linked to its chapter section,
    claim, paper, ours, verdict) with its criterion, control, cause, explanation and
    robustness below it, then each paper's robustness figure found in ``figures``."""
    from repro.claims import COLUMN_LEGEND, LEGEND, VERDICTS, load_claims, summary_line
    from repro.registry import item_order
    from repro.robustness import robustness_text

    df = load_claims(claims_csv) if claims_csv else load_claims()
    df = df.iloc[sorted(range(len(df)), key=lambda i: item_order(df.iloc[i]["item"]))]
    links = links or {}
    rows = []
    for _, r in df.iterrows():
        item = r["item"]
        ident = (f'<a href="{escape(section_link(links[item], html=True))}">{escape(item)}</a>'
                 if item in links else escape(item))
        rob = robustness_text(item) or ("n/a" if r["verdict"] == "n/a" else "not studied")
        rows.append(([f"<strong>{ident}</strong>", _text(r["claim"]), _text(r["paper"]),
                      _text(r["ours"]), verdict_html(r["verdict"])],
                     [(k, _text(r[k])) for k in ("criterion", "control", "cause",
                                                 "explanation")]
                     + [("robustness", _text(rob))]))
    legend = "; ".join(f"**{v}**: {LEGEND[v]}" for v in VERDICTS)
    page = (WIDE_PAGE + "# Reproduction table\n\n"
            "Every claim of the papers with the paper's value, ours, the rule stated before "
            "running, and the verdict that follows from the rule and the recorded results "
            "(`python -m repro claims` prints the same table; `python -m repro claims --item "
            "ID` one row). Each item ID links to its section in the chapter; the line under "
            "each row gives the criterion, the negative control, the cause of a failure, the "
            "explanation and how the verdict fares over the open choices.\n\n"
            f"{summary_line(df)}.\n\n{legend}. {COLUMN_LEGEND}. **robustness**: how many "
            "settings of the choices the paper leaves open give the same verdict "
            "(`make robustness`).\n\n"
            + html_table(["item", "claim", "paper", "ours", "verdict"], rows, "repro-claims"))
    figs = [(p, figures / f"{p.letter}-robustness.png") for p in registry.papers()
            if p.is_paper and figures is not None]
    figs = [(p, f) for p, f in figs if f.is_file()]
    if figs:
        page += ("\n## Robustness of the verdicts\n\n"
                 "Each study recomputes a paper's verdicts with the table's rules at other "
                 "values of the choices the paper leaves open, one at a time and in random "
                 "joint draws (`make robustness`, `results/robustness/<L>.json`).\n\n")
        for p, f in figs:
            width = display_width(f)
            page += (f"### {p.letter}: {p.short}\n\n```{{image}} figures/{f.name}\n"
                     f":alt: {p.letter}: verdicts over the open choices\n"
                     + (f":width: {width}px\n" if width else "") + "```\n\n")
    return page


#: Screen pixels per inch of figure at which the book shows a figure whose size it sets:
#: the fonts keep their point size at the 96-100 px per inch of a screen.
SCREEN_PX_PER_INCH = 100


def display_width(png: Path) -> int | None:
    """The width in pixels at which to show ``png`` so that one inch of the figure takes
    :data:`SCREEN_PX_PER_INCH` pixels (from the dpi saved in the file), or None if the file
    records no dpi."""
    from PIL import Image

    with Image.open(png) as im:
        dpi = im.info.get("dpi")
        return round(im.size[0] / float(dpi[0]) * SCREEN_PX_PER_INCH) if dpi else None


def gallery_entries() -> list[dict]:
    """The gallery's entries from the registry: every item with a figure, then the
    animations (``item``, ``figure`` file name, ``paper`` caption, ``kind``)."""
    its = registry.items()
    out = [{"item": i.id, "figure": f"{i.figure}.png", "paper": i.caption, "kind": ""}
           for i in its if i.figure]
    out += [{"item": i.id, "figure": i.animation, "paper": i.caption or "the method at work",
             "kind": " (animation)"} for i in its if i.animation]
    return out


def gallery_page(entries: list[dict], figures: Path, verdicts: dict | None = None,
                 links: dict | None = None) -> str:
    """The gallery: each item's figure with what the paper shows there, the item's verdict
    (from ``verdicts``) and a link to its chapter section (from ``links``, as
    :func:`item_sections` gives them).

    Raises ValueError naming the item when a listed figure is missing, so the book cannot
    silently drop one.
    """
    verdicts, links = verdicts or {}, links or {}
    animated = {e["item"] for e in entries if e.get("kind")}
    lines = ["# Gallery", "",
             "Each item of the papers beside our figure, with its verdict in the "
             "[reproduction table](table.md) and a link to the chapter section that makes it. "
             "The papers' images are not reproduced; their captions say what they show.", ""]
    for entry in entries:
        item = entry["item"]
        if not (figures / entry["figure"]).is_file():
            raise ValueError(f"gallery item {item}: no figure {figures / entry['figure']}")
        lines += [f"## {item}{entry.get('kind', '')}", "", f"**The paper:** {entry['paper']}.",
                  ""]
        facts = []
        if verdicts.get(item):
            facts.append(f"**Verdict:** {verdicts[item]}")
        if item in links:
            stem, sec = links[item]
            title = sec.markdown or sec.title if sec else "the chapter"
            facts.append(f"**In chapter {stem[:2]}:** [{title}]({section_link(links[item])})")
        if item in animated and not entry.get("kind"):
            from myst_parser.slugs import github_slugify

            facts.append(f"**Animation:** [{item} at work]"
                         f"(#{github_slugify(f'{item} (animation)')})")
        if facts:
            lines += [" · ".join(facts), ""]
        lines += [f"```{{image}} figures/{entry['figure']}",
                  f":alt: {item}: our figure", "```", ""]
    return "\n".join(lines)


BENCH_LEGEND = (
    "**met** says whether the time per call is within the row's target (a target `>= k x` on "
    "the ratio is met when the row runs at least k times faster than its baseline). A target "
    "is either a time a paper states for its own machine and code (the row's note names it; "
    "a *no* then compares our Python on this machine with the paper's implementation) or a "
    "budget of ours for a fast path. A *no* is a measurement, reported as it is: no test "
    "asserts a time.")


def bench_page(bench_json: Path, links: dict | None = None) -> str | None:
    """The benchmarks page from ``results/bench.json`` (:func:`repro.bench.write_json`), or
    None when it does not exist; ValueError naming the file if it is not a results file.

    A compact row per benchmark (time per call, target, met, ratio) with its baseline and note
    below, and the rows that miss their target listed with what they were measured against.
    """
    if not bench_json.is_file():
        return None
    from dataclasses import fields

    from repro.bench import BenchRow, _fmt, read_json

    doc = read_json(bench_json)
    names = {f.name for f in fields(BenchRow)}
    try:
        rows = [BenchRow(**{k: v for k, v in r.items() if k in names}) for r in doc["rows"]]
    except TypeError as exc:
        raise ValueError(f"{bench_json}: a row is not a benchmark row ({exc})") from None
    machine = doc.get("machine", {})
    where = ", ".join(f"{k} {machine[k]}" for k in ("cpu", "cores", "python", "numpy")
                      if k in machine)
    met = {None: "", True: "yes", False: "no"}
    table = [([_text(r.name), _text(_fmt(r.seconds)), _text(r.target_text()),
               f'<span class="repro-met-{met[r.met] or "none"}">{met[r.met]}</span>',
               "" if r.ratio is None else f"{r.ratio:.1f}x"],
              [("baseline", _text(f"{r.baseline} ({_fmt(r.baseline_seconds)})")
                if r.baseline else ""), ("note", _text(r.note))]) for r in rows]
    missed = [r for r in rows if r.met is False]
    why = (links or {}).get("P-C2 why") or (links or {}).get("P-C2")
    page = (WIDE_PAGE + "# Benchmarks\n\n"
            "Time per call and the ratio against a baseline timed in the same run "
            "(`make bench`, i.e. `python -m repro bench`). Timings depend on the machine and "
            "are reported, not checked.\n\n"
            f"Stored run: {doc.get('created', 'date not recorded')}"
            + (f"; {where}" if where else "") + ".\n\n" + BENCH_LEGEND + "\n\n")
    if missed:
        page += f"{len(missed)} of {len(rows)} rows miss their target:\n\n" + "".join(
            f"- {r.name}: {_fmt(r.seconds)} against {r.target_text()}"
            + (f" ({r.note})" if "paper" in r.note else " (our budget)") + "\n"
            for r in missed)
        if why and any(r.name.startswith("H(u) exact") for r in missed):
            page += ("\nWhy the exact entropy rows (H(u), Porta's P-C2) cannot meet our budgets "
                     f"on this machine: [chapter {why[0][:2]}]({section_link(why)}) counts the "
                     "arithmetic an exact evaluation needs and times each operation here, which "
                     "gives the time below which no exact evaluation can go.\n")
        page += "\n"
    return page + html_table(["benchmark", "per call", "target", "met", "ratio"], table,
                             "repro-bench")
