"""Items that take under a second (T-M1, T-C3, M-F2, M-T1, H-T1, H-T1-sim, H-F3)
recomputed at the notebook's config and seed count equal their recorded results key for key
(floats as record() rounds them, to 6 digits)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from repro import registry
from repro.paths import REPO_RESULTS
from repro.reference import result_path


def _plain(v):
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float):
        return round(v, 6)
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


@pytest.mark.parametrize("item", ["T-M1", "T-C3", "M-F2", "M-T1", "H-T1", "H-T1-sim",
                                  "H-F3"])
def test_recomputed_results_equal_the_recorded(item):
    recorded = json.loads(result_path(item, REPO_RESULTS).read_text())
    recorded.pop("_rules", None)
    got = {k: _plain(v) for k, v in registry.compute(item).items()}
    assert got == recorded


def test_t_m1_counts_by_a_literal_loop():
    """The three fractions recounted case by case with the same solvers."""
    from repro.experiments.kluge import items as KI
    from repro.experiments.kluge.config import KlugeConfig

    cfg = KlugeConfig()
    rng = np.random.default_rng(cfg.m1_case_seed)
    counts = {"flow": 0, "greedy": 0, "networkx": 0}
    sizes = set()
    for _ in range(60):
        n, m = rng.integers(1, cfg.m1_max_objects + 1, 2)
        sizes |= {int(n), int(m)}
        old, new = rng.uniform(0, 3, (n, 2)), rng.uniform(0, 3, (m, 2))
        c = KI.cost_matrix(old, new)
        best = KI.assignment_cost(c, *KI.brute_force_assign(old, new, cfg.m1_gate))
        for name, fn, tol in (("flow", KI.flow_assign, 1e-9), ("greedy", KI.greedy_assign, 1e-9),
                              ("networkx", KI.flow_assign_networkx, 1e-5)):
            got = KI.assignment_cost(c, *fn(old, new, cfg.m1_gate))
            counts[name] += bool(got[0] == best[0] and abs(got[1] - best[1]) < tol)
    assert sizes == set(range(1, cfg.m1_max_objects + 1))  # every size from 1 to the maximum
    assert KI.t_m1(cfg, 60) == {"n_cases": 60, "flow_optimal_frac": counts["flow"] / 60,
                                "greedy_optimal_frac": counts["greedy"] / 60,
                                "networkx_optimal_frac": counts["networkx"] / 60}
    assert counts["greedy"] < 60  # greedy misses some optimum: the fractions differ
