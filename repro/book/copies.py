"""The notebooks as the book shows them: without widgets, with a note naming the set-up
cell's imports."""

from __future__ import annotations

import ast
import json
import re


def setup_note(source: str) -> str | None:
    """A Markdown note naming what a folded set-up cell imports and defines (the short names
    later cells use), or None when the cell imports nothing."""
    code = "\n".join(line for line in source.splitlines()
                     if not line.lstrip().startswith(("%", "!")))
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return None
    aliases, plain, by_module, defined = [], [], {}, []
    for node in tree.body:
        if isinstance(node, ast.Import):
            for a in node.names:
                (aliases.append(f"`{a.asname}` ({a.name})") if a.asname
                 else plain.append(f"`{a.name}`"))
        elif isinstance(node, ast.ImportFrom):
            for a in node.names:
                if a.asname:
                    aliases.append(f"`{a.asname}` ({node.module}.{a.name})")
                else:
                    by_module.setdefault(node.module, []).append(f"`{a.name}`")
        elif isinstance(node, ast.Assign):
            defined += [f"`{t.id}`" for t in node.targets if isinstance(t, ast.Name)]
        elif isinstance(node, ast.FunctionDef | ast.ClassDef):
            defined.append(f"`{node.name}`")
    if not (aliases or plain or by_module):
        return None
    parts = []
    if aliases:
        parts.append("the short names " + ", ".join(aliases))
    if plain:
        parts.append("the modules " + ", ".join(plain))
    if by_module:
        n = sum(len(v) for v in by_module.values())
        parts.append(f"{n} names under their own names from " + ", ".join(by_module))
    text = ("**Set-up.** The first code cell (folded: *Show code cell source*) imports "
            + "; ".join(parts) + ".")
    if defined:
        text += " It also sets " + ", ".join(dict.fromkeys(defined)) + "."
    return text


def with_setup_note(nb: dict) -> dict:
    """``nb`` with :func:`setup_note`'s note in a Markdown cell before its first code cell,
    when that cell's code is folded (``hide-input``) or removed."""
    cells = nb.get("cells", [])
    first = next((k for k, c in enumerate(cells) if c.get("cell_type") == "code"), None)
    if first is None:
        return nb
    tags = set(cells[first].get("metadata", {}).get("tags", []))
    if not tags & {"hide-input", "remove-input", "hide-cell"}:
        return nb
    src = cells[first]["source"]
    note = setup_note(src if isinstance(src, str) else "".join(src))
    if note:
        cells.insert(first, {"cell_type": "markdown", "id": "repro-setup-note", "metadata": {},
                             "source": note})
    return nb


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def without_widgets(notebook_json: str) -> str:
    """The notebook without widget state and widget views (progress bars): a static page
    cannot run them, and their text twin is the finished bar in the stream output."""
    return json.dumps(_without_widgets(json.loads(notebook_json)), ensure_ascii=False)


_TH = re.compile(r"(<th[^>]*>)([^<]*)(</th>)")


def breakable_headers(html: str) -> str:
    """A pandas table's column names with a line-break opportunity after each ``_``, so that
    ``contact_events_toward_out_of_view`` wraps at its words instead of widening the table."""
    if 'class="dataframe' not in html:
        return html
    return _TH.sub(lambda m: m[1] + m[2].replace("_", "_<wbr>") + m[3], html)


def _without_widgets(nb: dict) -> dict:

    nb.get("metadata", {}).pop("widgets", None)
    for cell in nb.get("cells", []):
        outputs = cell.get("outputs", [])
        for out in outputs:
            data = out.get("data", {})
            data.pop(WIDGET_VIEW, None)
            if "text/html" in data:
                html = data["text/html"]
                html = html if isinstance(html, str) else "".join(html)
                data["text/html"] = breakable_headers(html)
        cell_outputs = [o for o in outputs if o.get("output_type") not in
                        ("display_data", "execute_result") or
                        set(o.get("data", {})) - {"text/plain"}]
        if "outputs" in cell:
            cell["outputs"] = cell_outputs
    return nb


def book_copy(notebook_json: str) -> str:
    """The notebook as the book shows it: without widgets, with the set-up note."""
    return json.dumps(with_setup_note(_without_widgets(json.loads(notebook_json))),
                      ensure_ascii=False)
