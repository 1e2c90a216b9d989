"""The README's generated sections: the notebooks, the gallery and the reproduction table.

Each section sits between two markers, ``<!-- NAME:start -->`` and ``<!-- NAME:end -->``, and
is rendered from the registry (:mod:`repro.registry`), the stored table
(``data/reference/claims.csv``) and the robustness results; ``repro claims --readme`` (``make
claims``) rewrites them, and ``tests/test_readme.py`` fails when one is stale. This module sits
above the claims engine and the robustness study, so neither imports the other.
"""

from __future__ import annotations

import os
from pathlib import Path

from repro import registry

SECTIONS = ("notebooks", "gallery", "claims")


class ReadmeError(ValueError):
    """The README has no (or broken) markers for a section."""


def item_link(item_id: str) -> str | None:
    """Where the README links an item ID: its chapter's notebook (the heading carries it)."""
    try:
        p = registry.paper(registry.item(item_id).letter)
    except registry.RegistryError:
        return None
    return f"notebooks/{p.notebook}.ipynb"


def notebooks_section() -> str:
    rows = ["| notebook | paper |", "|---|---|"]
    for p in registry.papers():
        rows.append(f"| [`{p.notebook}`](notebooks/{p.notebook}.ipynb) | {p.short} |")
    return "\n".join(rows) + "\n"


def gallery_rows(link=item_link) -> list[tuple[str, str, str, str]]:
    """``(item, item as link, what the paper shows, figure file)`` of every gallery item."""
    out = []
    for it in registry.items():
        if it.figure:
            url = link(it.id)
            out.append((it.id, f"[{it.id}]({url})" if url else it.id, it.caption,
                        f"{it.figure}.png"))
    return out


def gallery_section() -> str:
    from repro.claims import load_claims

    verdicts = dict(zip(*[load_claims()[c] for c in ("item", "verdict")], strict=True))
    lines = ["| item | the paper | verdict | ours |", "|---|---|---|---|"]
    for item_id, shown, caption, fig in gallery_rows():
        lines.append(f"| {shown} | {caption} | {verdicts.get(item_id, '')} | "
                     f'<img src="figures/{fig}" width="420"> |')
    anims = [it for it in registry.items() if it.animation]
    if anims:
        lines += ["", "Animations of the methods at work: " + ", ".join(
            f"[{it.id}](figures/{it.animation})" for it in anims) + "."]
    return "\n".join(lines) + "\n"


def claims_section() -> str:
    from repro.claims import claims_markdown
    from repro.robustness import robustness_text

    return claims_markdown(robustness=robustness_text, link=item_link)


RENDER = {"notebooks": notebooks_section, "gallery": gallery_section, "claims": claims_section}


def markers(name: str) -> tuple[str, str]:
    return f"<!-- {name}:start -->", f"<!-- {name}:end -->"


def replace_section(text: str, name: str, body: str, where: str = "README.md") -> str:
    start, end = markers(name)
    if text.count(start) != 1 or text.count(end) != 1:
        raise ReadmeError(f"{where}: needs exactly one {start} and one {end} to write the "
                          f"{name} section between (found {text.count(start)} and "
                          f"{text.count(end)})")
    head, rest = text.split(start, 1)
    if end not in rest:
        raise ReadmeError(f"{where}: {end} comes before {start} (swapped markers)")
    _, tail = rest.split(end, 1)
    return head + start + "\n" + body + end + tail


def check_markers(text: str, where: str = "README.md") -> None:
    """Every section's two markers exactly once, the start before the end, and no section
    inside or across another (which writing one would destroy); else one ReadmeError line."""
    spans = []
    for name in SECTIONS:
        start, end = markers(name)
        replace_section(text, name, "", where)  # exactly one of each, in order
        spans.append((text.index(start), text.index(end), name))
    spans.sort()
    for (_, e1, a), (s2, _, b) in zip(spans, spans[1:], strict=False):
        if s2 < e1:
            raise ReadmeError(f"{where}: the {b} section starts inside the {a} section "
                              f"(markers out of order)")


def render_readme(text: str, where: str = "README.md") -> str:
    """``text`` with every generated section rendered anew."""
    check_markers(text, where)
    for name in SECTIONS:
        text = replace_section(text, name, RENDER[name](), where)
    return text


def write_readme(path: Path) -> bool:
    """Rewrite the generated sections of the README at ``path`` (atomically); True if it
    changed. The README is read by :func:`repro.datafiles.read_text` (a directory, a FIFO or
    text that is not UTF-8 is one line naming it)."""
    from repro.datafiles import read_text

    text = read_text(path, "README", ReadmeError)
    new = render_readme(text, path.name)
    if new == text:
        return False
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_text(new, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        raise ReadmeError(f"{path}: cannot write it ({exc.strerror or exc})") from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return True
