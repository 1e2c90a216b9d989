"""failure_merge (section 6's merge of two people) pinned on its script, worked by hand.

The two people start at (3, 2) and (3.3, -2), are driven in the scan period 1 / 3 s of each
cycle to the formation (3, 0.25) and (3.3, -0.15), reached after 8 cycles (a share
s = min(k / 8, 1) of the way after k cycles), and from cycle 10 walk on along +x at 0.6 m
per second; the log of cycle k records where they were when it began. The robot stands at
the origin; the scene tracks by flow only, without the guide and without other people.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from repro.experiments.kluge.failures import failure_merge


@pytest.fixture
def merge():
    return failure_merge()


def _where(k):
    """The two people's positions at the start of cycle k, by hand."""
    s = min(k / 8.0, 1.0)
    fwd = max(0.0, k - 10) * 0.6 / 3.0
    return (np.array([3.0 + fwd, 2.0 - 1.75 * s]), np.array([3.3 + fwd, -2.0 + 1.85 * s]))


def test_the_scene_and_its_defaults(merge):
    sc = merge["scene"]
    assert sc.cfg.methods == ("flow",) and sc.cfg.guide is False and sc.cfg.n_people == 0
    assert [p.name for p in sc.world.people] == ["left", "right"]
    assert len(merge["rows"]) == 24 and [r["cycle"] for r in merge["rows"]] == list(range(24))
    assert all(np.array_equal(c.pose, [0.0, 0.0, 0.0]) for c in sc.log)
    # the default seed is 0
    assert sc.rng.bit_generator.state == failure_merge(seed=0)["scene"].rng.bit_generator.state


def test_the_people_follow_the_script(merge):
    sc = merge["scene"]
    for k, c in enumerate(sc.log):
        assert c.gt_names[:2] == ["left", "right"]
        a, b = _where(k)
        np.testing.assert_allclose(c.gt_pos[0], a, atol=1e-9, err_msg=f"cycle {k}")
        np.testing.assert_allclose(c.gt_pos[1], b, atol=1e-9, err_msg=f"cycle {k}")


def test_the_gap_between_their_outlines(merge):
    for k, row in enumerate(merge["rows"]):
        a, b = _where(k)
        assert row["gap"] == pytest.approx(math.dist(a, b) - 0.5, abs=1e-9)
    assert merge["rows"][0]["gap"] == pytest.approx(math.sqrt(0.3 ** 2 + 4.0 ** 2) - 0.5)
    assert merge["rows"][8]["gap"] == pytest.approx(0.0, abs=1e-9)  # touching from cycle 8
