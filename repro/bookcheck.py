"""Checks of the built HTML book that ``sphinx-build -W`` does not make (``make book``).

Sphinx passes a page whose maths did not render: a ``$`` that Markdown did not pair, or a
continuation line of a list item that starts with ``+ `` or ``- `` (Markdown reads it as a new
item and the equation falls apart into raw TeX). ``python -m repro.bookcheck HTML_DIR
[SRC_DIR]`` fails (exit 1, one line per problem) on

- raw TeX in the text of a page, outside rendered maths and code: a ``$``, a TeX command
  such as ``\\mathrm`` or ``\\frac``, or ``^{``/``_{`` groups;
- a list item that swallowed an equation: a nested item whose text outside maths has no word
  in it (``+ 2h^2`` split off the item above);
- in the notebooks laid out in ``SRC_DIR`` (``build/book-src``): a Markdown line that starts
  with a list marker while a ``$`` or ``$$`` opened on an earlier line is still open, named by
  its line in the notebook's py:percent twin (``notebooks/NN_name.py:118``);
- an internal link whose page or anchor does not exist in the built HTML (the item IDs of the
  table and the gallery link to their chapter's sections), or an image that is not there.
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

#: Text patterns that mean maths did not render (outside maths, code and scripts).
RAW_TEX = (
    (re.compile(r"\$"), "a stray $"),
    (re.compile(r"\\[A-Za-z]{2,}"), "a raw TeX command"),
    (re.compile(r"[\^_]\{"), "a raw TeX ^{ or _{ group"),
)
SKIPPED_TAGS = {"script", "style", "pre", "code", "kbd", "samp", "textarea", "svg",
                "mjx-container", "math", "template"}
SKIPPED_CLASSES = {"math", "highlight", "MathJax"}
VOID_TAGS = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta",
             "source", "track", "wbr"}
#: Pages Sphinx generates with no content of ours.
GENERATED_PAGES = {"genindex.html", "search.html", "py-modindex.html"}
LIST_MARKER = re.compile(r"^\s*(?:[-+*]|\d+[.)])\s")


@dataclass
class Page:
    """What :class:`_Reader` collects from one HTML page."""

    ids: set[str] = field(default_factory=set)
    links: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


class _Reader(HTMLParser):
    """Text outside maths and code, list items, ids and links of one page's article."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.page = Page()
        self.stack: list[tuple[str, bool]] = []  # (tag, skipped)
        self.section = ""  # id of the innermost section seen, for messages
        self.in_article = False
        self.article_depth = 0
        self.items: list[dict] = []  # open <li>: text outside maths, whether nested, maths seen
        self.has_article = False

    def _skipping(self) -> bool:
        return any(skipped for _, skipped in self.stack)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.page.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.page.links.append(a["href"])
        if tag == "img" and a.get("src") and not a["src"].startswith("data:"):
            self.page.links.append(a["src"])
        if tag in VOID_TAGS:
            return
        classes = set((a.get("class") or "").split())
        skipped = tag in SKIPPED_TAGS or bool(classes & SKIPPED_CLASSES)
        if tag == "article" and "bd-article" in classes:
            self.in_article, self.has_article = True, True
            self.article_depth = len(self.stack)
        if tag == "section" and a.get("id"):
            self.section = a["id"]
        if tag == "li" and self.in_article:
            nested = any(t == "li" for t, _ in self.stack)
            self.items.append({"text": "", "nested": nested, "maths": False})
        if skipped and self.items and ("math" in classes or tag == "mjx-container"):
            self.items[-1]["maths"] = True
        self.stack.append((tag, skipped))

    def handle_endtag(self, tag):
        if tag in VOID_TAGS:
            return
        while self.stack:
            open_tag, _ = self.stack.pop()
            if open_tag == "li" and self.items:
                self._close_item(self.items.pop())
            if open_tag == "article" and len(self.stack) == self.article_depth:
                self.in_article = False
            if open_tag == tag:
                break

    def _close_item(self, item):
        text = item["text"].strip()
        if item["nested"] and (text or item["maths"]) and not re.search(r"[A-Za-z]{2,}", text):
            self._problem("a list item holding only maths or operators "
                          f"({text[:40] or 'maths'!r}): a continuation line of the item above "
                          "starts with '+ ', '- ' or '* '; end the line above with the operator "
                          "instead")

    def handle_data(self, data):
        if not self.in_article or self._skipping():
            return
        if self.items and self.stack and self.stack[-1][0] not in ("ul", "ol"):
            self.items[-1]["text"] += data
        found = [(m, what) for pattern, what in RAW_TEX if (m := pattern.search(data))]
        if found:  # one line per text run: what was found, around the first hit
            first = min(m.start() for m, _ in found)
            snippet = " ".join(data[max(0, first - 30):first + 50].split())
            self._problem(f"{', '.join(what for _, what in found)} outside rendered maths: "
                          f"{snippet!r}")

    def _problem(self, text):
        where = f"#{self.section}" if self.section else ""
        line, _ = self.getpos()
        self.page.problems.append(f"line {line}{' (' + where + ')' if where else ''}: {text}")


def read_page(html: str) -> Page:
    """The ids, links and rendering problems of one built page."""
    reader = _Reader()
    reader.feed(html)
    reader.close()
    if not reader.has_article:  # not a theme page: check the whole body
        reader = _Reader()
        reader.in_article = reader.has_article = True
        reader.feed(html)
        reader.close()
    return reader.page


def check_html(html_dir: Path) -> list[str]:
    """Rendering problems and broken internal links of every content page under ``html_dir``."""
    html_dir = Path(html_dir)
    pages = {p.relative_to(html_dir).as_posix(): read_page(p.read_text("utf-8"))
             for p in sorted(html_dir.rglob("*.html"))
             if not p.relative_to(html_dir).parts[0].startswith("_")}
    if not pages:
        return [f"{html_dir}: no HTML pages (run sphinx-build first)"]
    problems = []
    for name, page in pages.items():
        if name in GENERATED_PAGES:
            continue
        problems += [f"{name}: {p}" for p in page.problems]
        for href in page.links:
            problem = _broken_link(name, href, pages, html_dir)
            if problem:
                problems.append(f"{name}: {problem}")
    return problems


def _broken_link(name: str, href: str, pages: dict[str, Page], html_dir: Path) -> str | None:
    url = urlsplit(href)
    if url.scheme or url.netloc or href.startswith(("mailto:", "javascript:")):
        return None
    path = unquote(url.path)
    if path:
        target = (Path(name).parent / path).as_posix()
        target = Path(target).as_posix()
        parts = []
        for part in target.split("/"):
            if part == "..":
                if parts:
                    parts.pop()
            elif part not in ("", "."):
                parts.append(part)
        target = "/".join(parts)
        if not target.endswith(".html"):  # an image, a download, _static/
            return None if (html_dir / target).exists() else f"link to a missing file {href}"
        if target not in pages:
            return f"link to a missing page {href}"
    else:
        target = name
    frag = unquote(url.fragment)
    if frag and frag not in pages[target].ids:
        return f"link to a missing anchor {href} (no id {frag!r} in {target})"
    return None


# ------------------------------------------------------------------------- Markdown sources

def split_list_markers(markdown: str) -> list[tuple[int, str]]:
    """Lines (0-based index, text) of ``markdown`` that start with a list marker while maths
    opened on an earlier line of the same paragraph is still open."""
    out = []
    inline = display = fenced = False
    for k, line in enumerate(markdown.splitlines()):
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            continue
        if fenced:
            continue
        if not line.strip():
            inline = display = False  # neither kind of maths crosses a blank line
            continue
        if (inline or display) and LIST_MARKER.match(line):
            out.append((k, line))
        text = re.sub(r"`[^`]*`", "", line.replace("\\$", ""))
        for token in re.findall(r"\$\$|\$", text):
            if token == "$$" and not inline:
                display = not display
            elif token == "$" and not display:
                inline = not inline
    return out


def _py_line(py_lines: list[str], cell_lines: list[str], k: int) -> int | None:
    """The 1-based line of the py:percent twin that holds line ``k`` of a Markdown cell."""
    want = [f"# {s}".rstrip() if s.strip() else "#" for s in cell_lines]
    for start in range(len(py_lines)):
        if [s.rstrip() for s in py_lines[start:start + len(want)]] == want:
            return start + k + 1
    return None


def check_notebook_sources(src_dir: Path, root: Path | None = None) -> list[str]:
    """Markdown lines of the notebooks in ``src_dir/notebooks`` that break a list item's maths,
    named by their line in the py:percent twin under ``root/notebooks`` when it has one."""
    src_dir = Path(src_dir)
    if root is None:
        from repro.paths import ROOT as root
    problems = []
    for nb in sorted((src_dir / "notebooks").glob("*.ipynb")):
        twin = Path(root) / "notebooks" / f"{nb.stem}.py"
        py_lines = twin.read_text("utf-8").splitlines() if twin.is_file() else []
        cells = json.loads(nb.read_text("utf-8")).get("cells", [])
        for c, cell in enumerate(cells):
            if cell.get("cell_type") != "markdown":
                continue
            text = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
            lines = text.splitlines()
            for k, line in split_list_markers(text):
                py = _py_line(py_lines, lines, k)
                where = f"notebooks/{twin.name}:{py}" if py else f"{nb.name} cell {c} line {k + 1}"
                problems.append(f"{where}: {line.strip()[:50]!r} starts with a list marker "
                                "inside maths: Markdown ends the equation and starts a new list "
                                "item; end the line above with the operator instead")
    return problems


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) not in (1, 2):
        print("usage: python -m repro.bookcheck HTML_DIR [SRC_DIR]", file=sys.stderr)
        return 2
    html_dir = Path(args[0])
    if not html_dir.is_dir():
        print(f"error: HTML_DIR {html_dir}: no such directory (run make book)", file=sys.stderr)
        return 2
    problems = check_html(html_dir)
    if len(args) == 2:
        problems = check_notebook_sources(Path(args[1])) + problems
    for p in problems:
        print(p)
    if problems:
        print(f"bookcheck: {len(problems)} problems in {html_dir} (raw TeX, a broken list "
              "item or a broken link)", file=sys.stderr)
        return 1
    print(f"bookcheck: {html_dir}: maths rendered, every internal link resolves")
    return 0


if __name__ == "__main__":
    sys.exit(main())
