"""Small helpers of the experiments pinned on hand-made inputs: P-F3's shape test, the
projection K-C1 compares with PCA, how T-M1 judges an assignment optimal, and failure_shift's
default seed and undriven robot."""

from __future__ import annotations

import pytest

from repro.experiments import porta
from repro.experiments.kluge import KlugeConfig
from repro.experiments.kluge import items as KI
from repro.experiments.kluge.failures import failure_shift
from repro.experiments.krose import KroseConfig, study


# ------------------------------------------------------------------------- shape_holds
def _names(m, suffix=""):
    return {f"median_img{k}_cm{suffix}": float(v) for k, v in enumerate(m, start=1)}


@pytest.mark.parametrize("m, holds", [
    # a rise of exactly RISE_TOL_CM (2 cm) is allowed; after 4 images exactly half the first
    ([40, 42, 30, 20, 20, 19, 18, 17], True),
    # a rise of 3 cm from image 2 to 3 (image 3 is still below image 1)
    ([40, 38, 41, 20, 19, 18, 17, 16], False),
    # after 4 images 21 cm: more than half of 40 (after 5 it would be 20)
    ([40, 30, 25, 21, 20, 19, 18, 17], False),
    # a rise of 8 cm from image 7 to 8: every image up to n_images counts
    ([40, 30, 25, 20, 19, 18, 17, 25], False),
])
def test_shape_holds_by_hand(m, holds):
    assert porta.shape_holds(_names(m)) is holds
    assert porta.shape_holds(_names(m, "_x"), suffix="_x") is holds


# ---------------------------------------------------------------------------- compared
def test_the_compared_projection_is_the_supervised_one_by_default():
    cfg = KroseConfig()
    assert cfg.projection == "supervised"
    assert study.compared(cfg, 2) is study.supervised(cfg, 2)


# -------------------------------------------------------------------------------- t_m1
def test_t_m1_counts_optimal_only_with_as_many_pairs_and_the_same_cost(monkeypatch):
    """Per case (pairs, total cost) of the brute force, the flow, greedy and networkx: the
    same number of pairs and a cost within 1e-9 (networkx: 1e-5) of the optimum is optimal;
    a cost 0.5 m higher or one pair fewer is not."""
    outcomes = iter([
        {"best": (2, 1.0), "flow": (2, 1.5), "greedy": (2, 1.0 + 5e-10), "nx": (1, 1.0)},
        {"best": (2, 1.0), "flow": (1, 1.0), "greedy": (2, 1.5), "nx": (2, 1.5)},
    ])
    case = {}

    def assign(tag):
        def f(old, new, gate):
            if tag == "best":
                case.update(next(outcomes))
            return (tag,)
        return f

    monkeypatch.setattr(KI, "brute_force_assign", assign("best"))
    monkeypatch.setattr(KI, "flow_assign", assign("flow"))
    monkeypatch.setattr(KI, "greedy_assign", assign("greedy"))
    monkeypatch.setattr(KI, "flow_assign_networkx", assign("nx"))
    monkeypatch.setattr(KI, "assignment_cost", lambda c, tag: case[tag])
    assert KI.t_m1(KlugeConfig(), 2) == {"n_cases": 2, "flow_optimal_frac": 0.0,
                                         "greedy_optimal_frac": 0.5,
                                         "networkx_optimal_frac": 0.0}


# ----------------------------------------------------------------------- failure_shift
def test_failure_shift_defaults_to_seed_0_and_does_not_drive_the_robot():
    sc = failure_shift(n_cycles=2)["scene"]
    assert sc.rng.bit_generator.state == \
        failure_shift(seed=0, n_cycles=2)["scene"].rng.bit_generator.state
    assert [c.vo for c in sc.log] == [None, None]  # no velocity-obstacle decision was made
