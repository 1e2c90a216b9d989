"""side_landmarks_by_raycast pinned on hand-made cases: the probes' places, reach and sides.

The shipped office agrees with its map everywhere, so the existing test sees only that an
open door can make a probe disagree. Here the disagreements are pinned exactly: doors opened
on every side of the corridors, corridor nodes of a hand-made map placed so that a probe line
lies just beyond the 1.5 m reach from a wall or passes through one open door, a person in the
way (people are ignored), a single probe per node, and the axis read from the shape of the
spec's corridor rectangles (the long side, x on a tie), not from where they are.
"""

from __future__ import annotations

from types import SimpleNamespace as NS

import numpy as np
import pytest

from repro.experiments.martin.map import WORLD_PATH, topomap_from_spec
from repro.experiments.martin.truth import side_landmarks_by_raycast
from repro.world import load_world

#: the doors on the north, south, west and east sides of the corridors, opened
OPENED = ("dN0", "dS1", "dW0", "dE0")
#: every probe of the 5 on node 1 north (dN0), node 5 south (dS1) and node 15 west (dW0)
#: and east (dE0) looks through the open door into its room: nothing within 1.5 m
WANT_OPENED = [(node, d, "open", "door") for node, d in ((1, 0), (5, 2), (15, 1), (15, 3))
               for _ in range(5)]


@pytest.fixture()
def world():
    return load_world(WORLD_PATH, seed=0)


def _open(world):
    for name in OPENED:
        world.set_door(name, True)
    return world


def test_open_doors_on_every_side_disagree_probe_by_probe(world):
    tm = topomap_from_spec(world.spec)
    got = side_landmarks_by_raycast(_open(world), tm)
    # 18 corridor nodes (the junction is not probed), 2 sides each, 5 probes a side
    assert got == {"n_probes": 180, "n_agree": 160, "disagree": WANT_OPENED}


def test_one_probe_per_node_is_allowed(world):
    tm = topomap_from_spec(world.spec)
    got = side_landmarks_by_raycast(_open(world), tm, n_probe=1)
    assert got == {"n_probes": 36, "n_agree": 32,
                   "disagree": [(1, 0, "open", "door"), (5, 2, "open", "door"),
                                (15, 1, "open", "door"), (15, 3, "open", "door")]}


def test_the_axis_is_the_long_side_of_the_spec_rectangle_wherever_it_lies(world):
    tm = topomap_from_spec(world.spec)
    _open(world)
    for c in world.spec["meta"]["martin"]["corridors"]:
        x0, y0, x1, y1 = c["rect"]
        c["rect"] = [x0 + 100.0, y0 + 50.0, x1 + 100.0, y1 + 50.0]
    assert side_landmarks_by_raycast(world, tm)["disagree"] == WANT_OPENED


def test_a_square_corridor_rectangle_is_probed_along_x(world):
    tm = topomap_from_spec(world.spec)
    _open(world)
    a = next(c for c in world.spec["meta"]["martin"]["corridors"] if c["name"] == "A")
    a["rect"] = [0.0, 0.0, 2.0, 2.0]
    assert side_landmarks_by_raycast(world, tm)["disagree"] == WANT_OPENED


def test_hand_made_nodes_pin_the_probe_points_and_the_reach(world):
    """Node 0 spans x 2..5 of corridor A: of its probes at x = 2.3, 2.9, 3.5, 4.1, 4.7 on
    y = 1 only x = 3.5 passes the open doors dN0 and dS0 (x 3..4). Node 1 spans y 4..7 of
    corridor B: only its probe at y = 5.5 passes dW0 and dE0 (y 5..6). Node 3 spans y 1.2..2
    of corridor A: its probe line y = 1.6 lies 1.6 m from the south wall, beyond the reach of
    1.5 m, so every probe south sees nothing; one of them (x = 1.5) passes a person at
    (1.5, 0.5), who is ignored. Node 2 is a junction and is not probed. The map says wall on
    every side, so each probe that sees an opening disagrees."""
    for name in ("dN0", "dS0", "dW0", "dE0"):
        world.set_door(name, True)
    world.add_person((1.5, 0.5), [], radius=0.2, standing=True)
    nodes = [NS(index=0, kind="corridor", rect=(2.0, 0.0, 5.0, 2.0), corridor="A"),
             NS(index=1, kind="corridor", rect=(28.0, 4.0, 30.0, 7.0), corridor="B"),
             NS(index=2, kind="junction", rect=(28.0, 0.0, 30.0, 2.0), corridor=None),
             NS(index=3, kind="corridor", rect=(0.0, 1.2, 3.0, 2.0), corridor="A")]
    tm = NS(nodes=nodes, sides=np.zeros((4, 4), int))  # 0: wall
    got = side_landmarks_by_raycast(world, tm)
    assert got == {"n_probes": 30, "n_agree": 21,
                   "disagree": [(0, 0, "open", "wall"), (0, 2, "open", "wall"),
                                (1, 1, "open", "wall"), (1, 3, "open", "wall"),
                                *[(3, 2, "open", "wall")] * 5]}
