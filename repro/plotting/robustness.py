"""Figure of a robustness study (:mod:`repro.robustness`): the verdict against each choice."""

from __future__ import annotations

import matplotlib.pyplot as plt

VERDICT_Y = {"not reproduced": 0, "partly": 1, "reproduced": 2}
MARKERS = ("o", "s", "^", "D", "v", "P")
COLOURS = {"not reproduced": "tab:red", "partly": "tab:orange", "reproduced": "tab:green"}


def _fmt(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def plot_robustness(rec: dict):
    """One panel per open choice: the verdict of each claim at each value tried (others at
    ours; our value circled), and a last panel with the random joint settings."""
    choices = rec["choices"]
    items = rec["items"]
    ours = next(r for r in rec["settings"] if r["kind"] == "ours")
    joint = [r for r in rec["settings"] if r["kind"] == "joint"]
    n = len(choices) + (1 if joint else 0)
    fig, axes = plt.subplots(1, n, figsize=(3.0 * n, 2.6), sharey=True, squeeze=False)
    axes = axes[0]
    offsets = {it: (k - (len(items) - 1) / 2) * 0.12 for k, it in enumerate(items)}
    marker = {it: MARKERS[k % len(MARKERS)] for k, it in enumerate(items)}
    for ax, c in zip(axes, choices, strict=False):
        for j, v in enumerate(c["values"]):
            row = ours if v == c["ours"] else next(
                (r for r in rec["settings"] if r["kind"] == "one" and r["changes"] == {
                    c["name"]: v}), None)
            if row is None:
                continue
            for it in items:
                verdict = row["verdicts"][it]["verdict"]
                ax.scatter(j, VERDICT_Y[verdict] + offsets[it], color=COLOURS[verdict], s=60,
                           marker=marker[it], edgecolor="k" if v == c["ours"] else "none",
                           linewidth=1.5)
        ax.set_xticks(range(len(c["values"])), [_fmt(v) for v in c["values"]])
        ax.set_xlim(-0.5, len(c["values"]) - 0.5)
        ax.set_title(c["name"], fontsize=9)
    if joint:
        ax = axes[-1]
        for j, r in enumerate(joint):
            for it in items:
                verdict = r["verdicts"][it]["verdict"]
                ax.scatter(j, VERDICT_Y[verdict] + offsets[it], color=COLOURS[verdict], s=60,
                           marker=marker[it])
        ax.set_xticks(range(len(joint)), [f"J{j + 1}" for j in range(len(joint))])
        ax.set_xlim(-0.5, len(joint) - 0.5)
        ax.set_title("random joint draws", fontsize=9)
    if len(items) > 1:
        for it in items:
            axes[0].scatter([], [], marker=marker[it], color="grey", label=it)
        fig.legend(fontsize=8, loc="lower center", ncol=len(items), bbox_to_anchor=(0.5, -0.08),
                   frameon=False)
    axes[0].set_yticks(list(VERDICT_Y.values()), list(VERDICT_Y))
    axes[0].set_ylim(-0.5, 2.5)
    seeds = ", ".join(f"{p['name']} {p['n_seeds']}" for p in rec["parts"])
    fig.suptitle(f"{rec['letter']}: verdicts of {', '.join(items)} over the open choices "
                 f"(seeds: {seeds}; ours outlined)", fontsize=10)
    fig.tight_layout()
    return fig
