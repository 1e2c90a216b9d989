"""The checks ``make book`` runs on the built HTML (repro.bookcheck)."""

import json
import os
import shutil
import subprocess

import pytest

from repro import bookcheck
from repro.paths import ROOT


def page(body: str) -> str:
    return f'<html><body><nav>$nav$</nav><article class="bd-article">{body}</article></body></html>'


def problems(body: str) -> list[str]:
    return bookcheck.read_page(page(body)).problems


def test_rendered_maths_code_and_scripts_pass():
    body = ('<section id="s"><p>The risk <span class="math notranslate nohighlight">'
            r'\(R = \mathrm{mean}\, x^{2}\)</span> is small.</p>'
            r'<div class="math notranslate nohighlight">\[\frac{a}{b}\]</div>'
            r'<pre>cost = "$5" \alpha</pre><p><code>\mathrm</code></p>'
            r'<script>var a = "$\frac";</script></section>')
    assert problems(body) == []


@pytest.mark.parametrize("text, what", [
    (r"exact: $$E\big[x\big] = 1", "a stray $"),
    (r"with L = \mathrm{diag}(C)", "a raw TeX command"),
    ("the factor (B^TB)^{-1/2}", "a raw TeX ^{ or _{ group"),
])
def test_raw_tex_outside_maths_is_named_with_its_section(text, what):
    found = problems(f'<section id="the-method"><p>{text}</p></section>')
    assert len(found) == 1 and what in found[0] and "#the-method" in found[0]


def test_text_outside_the_article_is_not_checked():
    assert bookcheck.read_page(page("<p>fine</p>")).problems == []


def test_a_nested_list_item_of_operators_only_is_a_split_equation():
    split = ('<ul><li><p>Loss. The integral is <span class="math">\\(a\\)</span></p>'
             '<ul><li><p>2h².</p></li></ul></li></ul>')
    found = problems(split)
    assert len(found) == 1 and "list item holding only maths" in found[0]
    maths_only = ('<ul><li><p>Loss.</p><ul><li><p><span class="math">\\(+ b\\)</span></p>'
                  '</li></ul></li></ul>')
    assert len(problems(maths_only)) == 1
    words = ('<ul><li><p>Loss.</p><ul><li><p>the sum <span class="math">\\(b\\)</span></p>'
             '</li></ul></li></ul><ul><li><p>2.</p></li></ul>')
    assert problems(words) == []  # a nested item with words, a top-level item of numbers


def test_split_list_markers_finds_continuation_lines_inside_maths_only():
    text = ("* *Loss.* The integral is exact:\n"
            "  $$E = \\sum_n w_n d_n\n"
            "    + 2h^2.$$\n"
            "* *Estimate.* with $L = D\n"
            "  - C - C^T$; and `$` in code\n"
            "- a new item $x$\n"
            "  - a nested item after closed maths\n"
            "\n"
            "$a\n"
            "\n"
            "- after a blank line the maths is closed\n"
            "```\n$x\n- code\n```\n")
    assert [k for k, _ in bookcheck.split_list_markers(text)] == [2, 4]


def test_notebook_sources_name_the_line_of_the_py_twin(tmp_path):
    py = tmp_path / "root" / "notebooks" / "07_x.py"
    py.parent.mkdir(parents=True)
    py.write_text("# %% [markdown]\n# Title\n#\n# * item $a\n#   + b$\n")
    nb = {"cells": [{"cell_type": "markdown", "source": ["Title\n", "\n", "* item $a\n",
                                                         "  + b$"]}]}
    (tmp_path / "src" / "notebooks").mkdir(parents=True)
    (tmp_path / "src" / "notebooks" / "07_x.ipynb").write_text(json.dumps(nb))
    found = bookcheck.check_notebook_sources(tmp_path / "src", tmp_path / "root")
    assert len(found) == 1 and found[0].startswith("notebooks/07_x.py:5: '+ b$'")


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


def test_broken_internal_links_are_reported(tmp_path):
    write(tmp_path / "index.html", page(
        '<a href="notebooks/a.html#k-f1-x">ok</a><a href="notebooks/a.html#gone">anchor</a>'
        '<a href="missing.html">page</a><a href="https://example.org/x.html#y">external</a>'
        '<a href="#top">self</a><a href="_images/f.png">file</a>'
        '<img src="_images/f.png"><img src="_images/gone.png"><img src="data:image/png;x">'))
    write(tmp_path / "notebooks" / "a.html", page('<section id="k-f1-x"><a href="../index.html">'
                                                  'up</a></section>'))
    write(tmp_path / "_images" / "f.png", "")
    found = bookcheck.check_html(tmp_path)
    assert len(found) == 4, found
    assert any("missing file _images/gone.png" in p for p in found)
    assert any("missing anchor notebooks/a.html#gone" in p for p in found)
    assert any("missing page missing.html" in p for p in found)
    assert any("#top" in p for p in found)  # index.html has no id "top"


def test_main_exit_status_and_usage(tmp_path, capsys):
    assert bookcheck.main([]) == 2
    assert bookcheck.main([str(tmp_path / "none")]) == 2
    write(tmp_path / "index.html", page("<p>clean</p>"))
    assert bookcheck.main([str(tmp_path)]) == 0
    write(tmp_path / "bad.html", page("<p>$x$</p>"))
    assert bookcheck.main([str(tmp_path)]) == 1
    assert "bad.html" in capsys.readouterr().out


def make_in_copy(copy, *targets):
    """``make TARGET`` in ``copy`` with this checkout's .venv, which make must not rebuild."""
    venv = ROOT / ".venv"
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    return subprocess.run(
        ["make", "--no-print-directory", f"VENV={venv}", "-o", f"{venv}/.installed-package",
         "-o", f"{venv}/.installed-from-lock", *targets],
        cwd=copy, env=env, capture_output=True, text=True, timeout=900)


@pytest.mark.skipif(shutil.which("make") is None or not (ROOT / ".venv" / "bin").is_dir(),
                    reason="needs make and .venv")
def test_make_book_fails_on_a_planted_raw_tex_equation(repo_copy):
    copy = repo_copy
    nb_path = copy / "notebooks" / "00_worlds_and_sensors.ipynb"
    nb = json.loads(nb_path.read_text("utf-8"))
    planted = ["* *Planted.* The sum is\n", "  $$S = \\mathrm{sum}_n a_n\n", "  + b.$$\n"]
    nb["cells"].insert(1, {"cell_type": "markdown", "id": "planted", "metadata": {},
                           "source": planted})
    nb_path.write_text(json.dumps(nb, ensure_ascii=False), encoding="utf-8")
    run = make_in_copy(copy, "book")
    out = run.stdout + run.stderr
    assert run.returncode != 0, out
    assert "repro.bookcheck" in out and "book: build/book/index.html" not in out
    lines = [line for line in run.stdout.splitlines() if line.strip()]
    assert lines and all("00_worlds_and_sensors" in line for line in lines
                         if not line.startswith((".venv", "/", "book source"))), out
    assert any("'+ b.$$' starts with a list marker inside maths" in line for line in lines), out
    assert any("stray $" in line and "sum" in line for line in lines), out
    assert not any("missing" in line for line in lines), out  # every link of the book resolves
