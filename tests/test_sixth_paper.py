"""A sixth paper, added as CONTRIBUTING.md's "Adding a paper" says, in a copy of the repository:
the claims engine, the README generator and the book's source layout accept it without a
change anywhere else.

The paper is minimal but complete: a letter and its line in ``repro.registry.PAPERS``, an
experiment package with ``items.py`` (``PAPER``, ``ITEMS`` with an item function and a negative
control), a rule with its control and cause in ``data/reference/Z.json``, results written by
``record`` and ``record_control``, its rows written by ``write_claims``, a figure and a
notebook stub with the item's heading.
"""

import json
import os
import subprocess
import sys
import textwrap

PACKAGE = {
    "__init__.py": '''
        """Paper Z (a test's sixth paper): a seeded draw that should exceed 0.9 on average."""

        from dataclasses import dataclass

        import numpy as np


        @dataclass(frozen=True)
        class ZetaConfig:
            bias: float = 0.45


        def trial(config: ZetaConfig, seed: int) -> dict:
            rng = np.random.default_rng(seed)
            return {"value": float(config.bias + 0.5 + 0.05 * rng.standard_normal())}
        ''',
    "items.py": '''
        """Paper Z: its reference, its notebook and its items."""

        from dataclasses import replace

        from repro.experiments.zeta import ZetaConfig, trial
        from repro.registry import Control, Item, Paper
        from repro.runner import run_trials

        PAPER = Paper(letter="Z", notebook="06_zeta", short="Zeta: a sixth paper",
                      authors="Ada Zeta, Bo Eta", title="A Sixth Paper", venue="Test Letters",
                      year=2024)


        def z_c1(config, n_seeds):
            df = run_trials(trial, config, n_seeds, workers=1, progress=False)
            return {"value_mean": float(df["value"].mean()), "n_seeds": int(n_seeds)}


        ITEMS = (
            Item("Z-C1", compute=z_c1, config=ZetaConfig, n_seeds=4, figure="Z-C1_value",
                 caption="Zeta, text: the mean value exceeds $0.9$",
                 control=Control(config=lambda c: replace(c, bias=0.0))),
        )
        ''',
}

RULES = {
    "Z-C1/value_mean": {"min": 0.0, "what": "mean of the seeded draws"},
    "_claims": {"Z-C1": {
        "claim": "the mean value exceeds 0.9", "paper": "> 0.9", "kind": "result",
        "criterion": "mean > 0.9; partly: > 0.8",
        "reproduced": "value_mean > 0.9", "partly": "value_mean > 0.8",
        "ours": "{value_mean:.2f} ({n_seeds} seeds)",
        "explanation": "a draw around bias + 0.5",
        "control": "the draw without its bias",
        "cause": {"ours": "value_mean < 0", "paper": "value_mean >= 0",
                  "why": "the draw's mean is {value_mean:.2f}"}}},
}

NOTEBOOK = '''\
    # ---
    # jupyter:
    #   jupytext:
    #     formats: ipynb,py:percent
    #   kernelspec:
    #     display_name: Python 3
    #     language: python
    #     name: python3
    # ---

    # %% [markdown]
    # # 06 · A sixth paper
    #
    # A stub: the method would be explained here.

    # %% tags=["hide-input"]
    import numpy as np

    from repro import registry

    # %% [markdown]
    # ## Z-C1 · The mean value exceeds $0.9$

    # %%
    registry.compute("Z-C1")
    '''

SCRIPT = '''
import json, sys
from pathlib import Path

import jupytext
import matplotlib.pyplot as plt

from repro import registry
from repro.book import build_source
from repro.claims import write_claims
from repro.plotting.common import savefig
from repro.readme import render_readme
from repro.reference import record, record_control

root = Path.cwd()
record("Z-C1", registry.compute("Z-C1"))  # what the notebook does
record_control("Z-C1", registry.compute_control("Z-C1"))
fig, ax = plt.subplots()
ax.plot([0, 1], [0, 1])
savefig(fig, "Z-C1_value")
write_claims("Z")
nb = jupytext.read(root / "notebooks" / "06_zeta.py")
jupytext.write(nb, root / "notebooks" / "06_zeta.ipynb")
readme = render_readme((root / "README.md").read_text("utf-8"))
toc = build_source(root / "build" / "book-src", root)
src = root / "build" / "book-src"
print(json.dumps({"letters": list(registry.letters()), "readme": readme, "toc": toc,
                  "table": (src / "table.md").read_text("utf-8"),
                  "gallery": (src / "gallery.md").read_text("utf-8"),
                  "index": (src / "index.md").read_text("utf-8"),
                  "papers": (src / "papers.md").read_text("utf-8")}))
'''


def run(cwd, *args, env):
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)


def test_a_sixth_paper_is_accepted_by_claims_readme_and_book(repo_copy):
    root = repo_copy
    registry_py = root / "repro" / "registry.py"
    text = registry_py.read_text("utf-8")
    last = '    ("H", "repro.experiments.humanoid"),\n'
    assert last in text  # the one line that registers a paper goes after the last paper's
    registry_py.write_text(text.replace(last, last + '    ("Z", "repro.experiments.zeta"),\n'))
    pkg = root / "repro" / "experiments" / "zeta"
    pkg.mkdir()
    for name, body in PACKAGE.items():
        (pkg / name).write_text(textwrap.dedent(body).lstrip(), encoding="utf-8")
    (root / "data" / "reference" / "Z.json").write_text(json.dumps(RULES, indent=1))
    (root / "notebooks" / "06_zeta.py").write_text(textwrap.dedent(NOTEBOOK), encoding="utf-8")
    env = {k: v for k, v in os.environ.items()
           if k not in ("REPRO_OUTPUT_DIR", "REPRO_SCALE", "REPRO_SCHEDULER")}

    made = run(root, "-c", SCRIPT, env=env)
    assert made.returncode == 0, made.stderr[-3000:]
    out = json.loads(made.stdout.strip().splitlines()[-1])
    assert out["letters"][-1] == "Z"

    check = run(root, "-m", "repro", "claims", "--check", env=env)
    assert check.returncode == 0, check.stdout + check.stderr
    assert "every row follows from its rule" in check.stdout
    row = run(root, "-m", "repro", "claims", "--item", "Z-C1", env=env)
    assert row.returncode == 0 and row.stdout.startswith("Z-C1: reproduced - the mean value")
    assert "control: rejected: the draw without its bias gives not reproduced" in row.stdout

    readme = out["readme"]
    assert "| [`06_zeta`](notebooks/06_zeta.ipynb) | Zeta: a sixth paper |" in readme
    assert "| [Z-C1](notebooks/06_zeta.ipynb) | Zeta, text: the mean value exceeds $0.9$ |" \
        in readme
    assert "[Z-C1](notebooks/06_zeta.ipynb) | the mean value exceeds 0.9 |" in readme

    assert "notebooks/06_zeta" in out["toc"] and "notebooks/06_zeta" in out["index"]
    assert '<a href="notebooks/06_zeta.html#z-c1--the-mean-value-exceeds-">Z-C1</a>' in \
        out["table"]
    assert "(notebooks/06_zeta.ipynb#z-c1--the-mean-value-exceeds-)" in out["gallery"]
    assert "figures/Z-C1_value.png" in out["gallery"]
    assert "## Z: A Sixth Paper" in out["papers"] and "Ada Zeta, Bo Eta (2024)" in out["papers"]
    copied = json.loads((root / "build" / "book-src" / "notebooks" / "06_zeta.ipynb").read_text())
    assert copied["cells"][1]["source"].startswith("**Set-up.**")  # before the folded imports
