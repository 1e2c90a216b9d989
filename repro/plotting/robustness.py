"""Figure of a robustness study (:mod:`repro.robustness`): the verdict of each claim at each
setting of the open choices, as a grid that reads like a table.

One row per setting (each value tried of each choice with the others at ours, then the random
joint draws), one column per claim; a cell's colour and word give the verdict, a grey cell a
setting that changes only choices the claim does not read (not an effective test of it), and
our setting is marked in bold with a frame. The figure is narrow and grows downwards, so its
text stays legible at the book's column width whatever the number of choices.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.patches import Patch, Rectangle

COLOURS = {"reproduced": "#4c9a2a", "partly": "#f0a030", "not reproduced": "#d0453a",
           "n/a": "#bbbbbb"}
WORDS = {"reproduced": "reproduced", "partly": "partly", "not reproduced": "not reproduced"}
UNUSED = "#e6e6e6"


def _fmt(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def setting_rows(rec: dict) -> list[tuple[str, str, dict | None, bool]]:
    """``(group, label, setting or None, is ours)`` per row of the grid, in order: the values
    of each choice (ours among them), then the joint draws."""
    ours = next(r for r in rec["settings"] if r["kind"] == "ours")
    rows = []
    for c in rec["choices"]:
        for v in c["values"]:
            if v == c["ours"]:
                rows.append((c["name"], f"{_fmt(v)} (ours)", ours, True))
                continue
            row = next((r for r in rec["settings"] if r["kind"] == "one"
                        and r["changes"] == {c["name"]: v}), None)
            rows.append((c["name"], _fmt(v), row, False))
    joint = [r for r in rec["settings"] if r["kind"] == "joint"]
    for j, r in enumerate(joint):
        rows.append(("random joint draws", f"draw {j + 1} ({len(r['changes'])} changed)", r,
                     False))
    return rows


def plot_robustness(rec: dict):
    """The verdict grid of one study record (``results/robustness/<L>.json``)."""
    items = rec["items"]
    rows = setting_rows(rec)
    groups = list(dict.fromkeys(g for g, *_ in rows))
    cell_w, cell_h, label_w = 1.25, 0.3, 2.6
    height = cell_h * (len(rows) + len(groups)) + 1.6
    fig, ax = plt.subplots(figsize=(label_w + cell_w * len(items), height))
    ax.set_xlim(0, len(items))
    n_lines = len(rows) + len(groups)
    ax.set_ylim(n_lines, -0.9)
    ax.axis("off")
    for k, it in enumerate(items):
        ax.text(k + 0.5, -0.35, it, ha="center", va="center", fontsize=10, weight="bold")
    y = 0
    yticks, ylabels = [], []
    for g in groups:
        ax.text(-0.04, y + 0.5, g, ha="right", va="center", fontsize=9.5, weight="bold",
                transform=ax.transData, clip_on=False)
        y += 1
        for group, label, setting, is_ours in rows:
            if group != g:
                continue
            ax.text(-0.08, y + 0.5, label, ha="right", va="center", fontsize=9,
                    weight="bold" if is_ours else "normal", clip_on=False)
            for k, it in enumerate(items):
                v = (setting or {}).get("verdicts", {}).get(it)
                if v is None:
                    colour, word = "white", "not run"
                elif not v.get("effective", True):
                    colour, word = UNUSED, "not used"
                else:
                    colour, word = COLOURS.get(v["verdict"], "white"), WORDS.get(
                        v["verdict"], v["verdict"])
                ax.add_patch(Rectangle((k + 0.03, y + 0.06), 0.94, 0.88, facecolor=colour,
                                       edgecolor="black" if is_ours else "white",
                                       linewidth=1.8 if is_ours else 0.5))
                dark = colour in (COLOURS["reproduced"], COLOURS["not reproduced"])
                ax.text(k + 0.5, y + 0.52, word, ha="center", va="center", fontsize=8.5,
                        color="white" if dark else "black",
                        weight="bold" if is_ours else "normal")
            yticks.append(y)
            ylabels.append(label)
            y += 1
    seeds = ", ".join(f"{p['name']} {p['n_seeds']}" for p in rec["parts"])
    ax.set_title(f"{rec['letter']}: verdicts over the open choices\n(seeds per part: {seeds}; "
                 "our setting framed)", fontsize=10.5, loc="left", x=-label_w / (cell_w *
                                                                          len(items)) * 0.95)
    handles = [Patch(facecolor=COLOURS[v], label=v) for v in WORDS]
    handles.append(Patch(facecolor=UNUSED, label="not used by the claim"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5 - 0.5 * label_w / (
        cell_w * len(items)), 0.0), ncol=2, frameon=False, fontsize=9)
    fig.subplots_adjust(left=label_w / (label_w + cell_w * len(items)), right=0.98,
                        top=1 - 0.75 / height, bottom=0.9 / height)
    return fig
