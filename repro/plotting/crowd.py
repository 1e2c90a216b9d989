"""Crowd cost growth (W-F7): seconds per steering step against the number of people."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np


def plot_crowd_growth(timings: dict):
    """Log-log plot of :func:`repro.benchmarks.crowd.growth_timings`: the array version and
    the reference loop, with n and n^2 guide lines through the array version's largest size
    (drawn over the upper decade of sizes)."""
    n = np.asarray(timings["n"], float)
    vec = np.asarray(timings["vectorised"], float) * 1e3
    ref = np.asarray(timings["reference"], float) * 1e3
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.loglog(n, vec, "o-", label="arrays + k-d tree (crowd_velocities)")
    ok = np.isfinite(ref)
    ax.loglog(n[ok], ref[ok], "s-", label="reference loop")
    top = n >= n[-1] / 10
    for power, style in ((1, ":"), (2, "--")):
        ax.loglog(n[top], vec[-1] * (n[top] / n[-1]) ** power, "k" + style, lw=0.8,
                  label=f"~ n^{power} (guide)")
    ax.set_xlabel("people (constant density)")
    ax.set_ylabel("ms per steering step")
    ax.set_title("W-F7 crowd cost growth")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig
