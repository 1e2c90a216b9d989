"""The chapter sections of item IDs: the anchors MyST gives the notebooks' headings.

Sphinx (MyST, ``myst_heading_anchors`` in ``book/conf.py``) gives every heading up to level
:data:`HEADING_ANCHORS` an HTML id, its GitHub-style slug; the book's generated pages link an
item ID to the section whose heading carries it. ``repro.bookcheck`` fails on a link whose
anchor the built HTML does not have.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from repro import registry

#: Heading levels that get an anchor (``myst_heading_anchors`` in ``book/conf.py``).
HEADING_ANCHORS = 3


@dataclass(frozen=True)
class Section:
    """A chapter heading: its level, its text without maths (``title``), its anchor and its
    Markdown as written (``markdown``, maths included)."""

    level: int
    title: str
    slug: str
    markdown: str = ""


def _markdown_parser():
    from markdown_it.renderer import RendererHTML
    from myst_parser.config.main import MdParserConfig
    from myst_parser.parsers.mdit import create_md_parser

    return create_md_parser(MdParserConfig(enable_extensions={"dollarmath", "amsmath"},
                                           dmath_double_inline=True), RendererHTML)


def notebook_sections(notebook: dict) -> list[Section]:
    """The headings of a notebook's Markdown cells with the anchors MyST gives them.

    As ``myst_parser`` does for ``myst_heading_anchors``: the slug is
    :func:`myst_parser.slugs.github_slugify` of the heading's text and code (not its maths),
    made unique in the page by ``-1``, ``-2``, ...; headings deeper than
    :data:`HEADING_ANCHORS` get none.
    """
    from myst_parser.slugs import github_slugify, unique_slug

    md = _markdown_parser()
    out, seen = [], set()
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") != "markdown":
            continue
        src = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
        tokens = md.parse(src)
        for k, tok in enumerate(tokens):
            level = int(tok.tag[1]) if tok.type == "heading_open" else 0
            if not level or level > HEADING_ANCHORS:
                continue
            title = "".join(c.content for c in tokens[k + 1].children or []
                            if c.type in ("text", "code_inline"))
            slug = unique_slug(github_slugify(title), seen)
            if slug:
                seen.add(slug)
                out.append(Section(level, title.strip(), slug, tokens[k + 1].content.strip()))
    return out


def item_section(item_id: str, secs: list[Section]) -> Section | None:
    """The section of ``item_id``: the first heading that starts with the ID, else the first
    that names it (``Part 2 · ... (H-WPG, H-F1)``), else the section of the item it extends
    (``H-T1`` for ``H-T1-sim``, ``T-F4`` for ``T-F4/setup``), else None."""
    pattern = re.escape(item_id) + r"(?![\w/-])"
    for rule in (r"^\W*" + pattern, r"(?<![\w/-])" + pattern):
        hit = next((s for s in secs if re.search(rule, s.title)), None)
        if hit:
            return hit
    base = re.match(r"[A-Z]+-[A-Z]+\d+", item_id)
    return item_section(base.group(0), secs) if base and base.group(0) != item_id else None


def item_sections(notebooks_dir: Path, item_ids) -> dict[str, tuple[str, Section | None]]:
    """``item -> (notebook stem, its section or None)`` for every item whose paper has a
    notebook in ``notebooks_dir``."""
    cache: dict[str, list[Section]] = {}
    out = {}
    for item_id in item_ids:
        try:
            stem = registry.paper(item_id.split("-", 1)[0]).notebook
        except registry.RegistryError:
            continue
        if stem not in cache:
            cache[stem] = read_sections(notebooks_dir / f"{stem}.ipynb")
        out[item_id] = (stem, item_section(item_id, cache[stem]))
    return out


def read_sections(path: Path) -> list[Section]:
    """:func:`notebook_sections` of the notebook at ``path`` (none if it does not exist)."""
    return notebook_sections(json.loads(path.read_text("utf-8"))) if path.is_file() else []


def later_section(notebooks_dir: Path, where: tuple[str, Section | None], word: str):
    """The first section of the same item (its title starts like ``where``'s) whose title
    has ``word``, else ``where``: ``P-C2 · Why the exact H(u) cannot reach 1 ms`` after
    ``P-C2 · The cost of evaluating all actions``."""
    stem, sec = where
    if sec is None:
        return where
    head = sec.title.split(" ", 1)[0]
    hit = next((x for x in read_sections(notebooks_dir / f"{stem}.ipynb")
                if x.title.startswith(head) and word in x.title.lower()), None)
    return (stem, hit or sec)


def section_link(where: tuple[str, Section | None], html: bool = False) -> str:
    """The link from a page at the book's root to an item's section (``.ipynb#slug`` for
    MyST Markdown, ``.html#slug`` inside raw HTML)."""
    stem, sec = where
    return f"notebooks/{stem}.{'html' if html else 'ipynb'}" + (f"#{sec.slug}" if sec else "")
