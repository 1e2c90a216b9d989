"""P-C2, the cost of evaluating all actions (Porta et al. 2003, sec. IV-B): the equality of the
vectorised H(u) with the literal Fig. 1 on a filter's belief, the growth of the literal
algorithm's cost in I and J, the timings of every evaluation and the arithmetic limit of the
exact kernel. Timings are of this machine and this run; the counts and equalities are
deterministic."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro.active.entropy import entropy_fast, entropy_fig1_literal, fast_path, select_action
from repro.experiments.porta.config import PortaConfig
from repro.experiments.porta.episode import pan_shifts, run_episode
from repro.experiments.porta.scene import _grid, appearance
from repro.registry import shared

__all__ = ["first_belief", "dense_belief", "fast_literal_equality", "cost_measurements"]


def first_belief(cfg: PortaConfig, seed: int = 0) -> tuple:
    """The belief after the first image of the run with ``seed`` at test pose
    ``cfg.test_index`` (particles, weights) and the 22 pan shifts from its pan."""
    return _first_belief(cfg, int(seed))


@shared
def _first_belief(cfg, seed):
    ep = run_episode(cfg, seed, keep_particles=True)
    return ep["particles"][0], ep["weights"][0], pan_shifts(cfg, ep["pan_index"][0])


def dense_belief(cfg: PortaConfig, n: int = 300, seed: int = 3) -> tuple:
    """``n`` particles spread uniformly over the grid area (random weights, seeded): a belief
    on which most views are proposed, so ``entropy_fast`` takes its dense path."""
    pos = _grid(cfg)["positions"]
    half = 0.5 * np.diff(np.unique(pos[:, 0]))[0]  # half a grid spacing around the grid
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.uniform(pos[:, 0].min() - half, pos[:, 0].max() + half, n),
                         rng.uniform(pos[:, 1].min() - half, pos[:, 1].max() + half, n),
                         rng.uniform(-np.pi, np.pi, n)])
    return x, rng.random(n)


@shared
def fast_literal_equality(cfg: PortaConfig) -> dict:
    """``entropy_fast`` against the literal Fig. 1 on both of its paths: the first belief of
    the action-model filter (a few dozen distinct states; all 22 pans, sparse) and
    :func:`dense_belief` (the first two pans, dense).

    Returns ``{path: {"particles", "actions", "max_abs_diff", "same_choice"}}``.
    """
    app = appearance(cfg)
    x1, w1, shifts = first_belief(replace(cfg, test_index=0, proposal="action"))
    x_d, w_d = dense_belief(cfg)
    eq = {}
    for xx, ww, ss in ((x1, w1, shifts), (x_d, w_d, shifts[:2])):
        hl = entropy_fig1_literal(app.entropy, xx, ww, ss)
        hf = entropy_fast(app.entropy, xx, ww, ss)
        eq[fast_path(app.entropy, xx, ww, ss)] = {
            "particles": len(xx), "actions": len(ss),
            "max_abs_diff": float(np.max(np.abs(hf - hl))),
            "same_choice": int(select_action(hf) == select_action(hl))}
    if set(eq) != {"sparse", "dense"}:
        raise RuntimeError(f"the equality check must reach both paths, got {sorted(eq)}")
    return eq


@shared
def cost_measurements(cfg: PortaConfig) -> dict:
    """Everything P-C2 measures, in one run: ``equality`` (:func:`fast_literal_equality`),
    ``growth`` (:func:`repro.benchmarks.entropy.growth`), ``rows``
    (:func:`repro.benchmarks.entropy.cost_rows`) and ``limit``
    (:func:`repro.benchmarks.entropy.limit_curve`)."""
    from repro.benchmarks import entropy as bench_entropy

    eq = fast_literal_equality(cfg)
    growth = bench_entropy.growth()
    rows = bench_entropy.cost_rows()
    lim = bench_entropy.limit_curve()
    return {"equality": eq, "growth": growth, "rows": rows, "limit": lim}


def cost_summary(m: dict) -> dict:
    """The P-C2 results dict of :func:`cost_measurements`."""
    from repro.benchmarks import entropy as bench_entropy

    rows, growth, lim = m["rows"], m["growth"], m["limit"]
    same = all(e["same_choice"] == 1 and e["max_abs_diff"] <= 1e-9
               for e in m["equality"].values())
    c2 = {"literal_s": rows[0].seconds, "exact_150_ms": rows[1].seconds * 1e3,
          "snapped_150_ms": rows[2].seconds * 1e3, "snapped_5000_ms": rows[3].seconds * 1e3,
          "exact_5000_ms": rows[4].seconds * 1e3, "fast_equals_literal": float(same),
          **{k: v for k, v in growth.items() if k.startswith(("exponent", "sizes", "J_", "I_"))}}
    for k in ("I", "J"):  # the sweep's ends, as numbers a check can guard
        sizes = growth[f"sizes_{k}"]
        c2[f"{k}_min"], c2[f"{k}_max"] = int(min(sizes)), int(max(sizes))
    sizes = list(lim["sizes"])
    for n in bench_entropy.TARGETS:
        i = sizes.index(n)
        c2[f"kernel_{n}_ms"] = float(lim["kernel_s"][i] * 1e3)
        c2[f"kernel_threads_{n}_ms"] = float(lim["kernel_threads_s"][i] * 1e3)
        c2[f"limit_{n}_ms"] = float(lim["limit_s"][i] * 1e3)
        c2[f"logs_{n}"] = int(lim["ops"][i]["logs"])
        c2[f"fma_{n}"] = int(lim["ops"][i]["fma"])
    return c2
