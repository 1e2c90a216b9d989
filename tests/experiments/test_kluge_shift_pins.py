"""failure_shift (section 6's assignment shift) pinned on its construction: 14 standing
objects on a half circle of radius 3 m, one angular spacing pi / 11 apart, the robot turning
by one spacing per scan from -spacing / 2, the scene's configuration, the frames' fields, and
the wrong-assignment counts recounted from the frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from repro.experiments.kluge.failures import failure_shift

S = math.pi / 11  # the angular spacing, pi / (n - 3) for n = 14


@pytest.fixture
def shift():
    # per test, not per module: mutmut runs only the tests that called the mutated function
    return failure_shift()


def test_the_objects_stand_on_the_half_circle(shift):
    sc = shift["scene"]
    assert [p.name for p in sc.world.people] == [f"p{i:02d}" for i in range(14)]
    assert all(p.standing for p in sc.world.people)
    want = {f"p{i:02d}": 3.0 * np.array([math.cos(a), math.sin(a)])
            for i, a in enumerate(-math.pi / 2 - S + S * np.arange(14))}
    got = sc.world.people_positions()
    for name, p in want.items():
        np.testing.assert_allclose(got[name], p, atol=1e-6)
    assert shift["spacing"] == pytest.approx(2 * 3.0 * math.sin(S / 2), abs=1e-12)


def test_the_robot_turns_one_spacing_per_scan_in_place(shift):
    frames = shift["frames"]
    assert len(frames) == 4
    for k, fr in enumerate(frames):
        assert set(fr) == {"who", "ids", "cog", "pose"}
        np.testing.assert_allclose(fr["pose"], [0.0, 0.0, (k - 0.5) * S], atol=1e-12)
        assert set(fr["ids"]) == {"flow", "greedy"}
        assert len(fr["who"]) == len(fr["cog"]) == len(fr["ids"]["flow"])
        # every object seen is one of the standing people (nearest centre within 0.5 m)
        assert fr["who"] and set(fr["who"]) <= {f"p{i:02d}" for i in range(14)}
    assert len(failure_shift(n_cycles=2)["frames"]) == 2


def test_the_scene_configuration(shift):
    cfg = shift["scene"].cfg
    assert cfg.methods == ("flow", "greedy") and cfg.guide is False and cfg.n_people == 0
    assert cfg.sigma == 0.0 and cfg.max_range == 5.0
    assert shift["gate"] == cfg.gate
    tight = failure_shift(gate=0.45, n_cycles=1)  # not the default margin (0.3)
    assert tight["scene"].cfg.v_obj_max == 0.0 and tight["scene"].cfg.gate_margin == 0.45


def test_wrong_assignments_recounted_from_the_frames(shift):
    for m in ("flow", "greedy"):
        first, bad = {}, 0
        for fr in shift["frames"]:
            for tid, who in zip(fr["ids"][m], fr["who"], strict=True):
                if tid in first and first[tid] != who:
                    bad += 1
                first.setdefault(tid, who)
        assert shift["wrong_assignments"][m] == bad
    assert shift["wrong_assignments"]["flow"] > 1
