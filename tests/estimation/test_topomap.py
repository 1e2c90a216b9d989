"""Tests of the map -> nodes -> states decomposition (Martín et al., sec 3.1)."""

import numpy as np
import pytest

from repro.estimation.markov import state_index
from repro.estimation.topomap import DOOR, OPEN, WALL, build_topomap, heading_to_dir


def l_office():
    """E-W corridor 10 m x 2 m, a N-S corridor at its east end, two doors and a room."""
    corridors = [
        {"name": "A", "rect": (0, 0, 10, 2)},
        {"name": "B", "rect": (8, 0, 10, 8)},
    ]
    doors = [
        ("d1", (2.0, 2.0), (3.0, 2.0)),  # north wall of A
        ("d2", (2.0, 0.0), (3.0, 0.0)),  # south wall of A, facing d1
        ("d3", (8.0, 4.0), (8.0, 5.0)),  # west wall of B
    ]
    rooms = [{"name": "R1", "rect": (2, 2.1, 4, 5), "door": "d1"}]
    return build_topomap(corridors, doors, rooms)


def test_nodes_neighbors_and_sides():
    tm = l_office()
    kinds = [n.kind for n in tm.nodes]
    # A: [0,2] wall, [2,3] doors both sides, [3,8] wall, [8,10] junction
    # B: junction, [2,4] wall, [4,5] door west, [5,8] wall; plus the room
    assert kinds.count("junction") == 1
    assert kinds.count("room") == 1
    assert tm.n_nodes == 3 + 1 + 3 + 1
    a0, a1, a2 = 0, 1, 2
    j = 3
    assert tm.neighbors[a0, 1] == a1 and tm.neighbors[a1, 3] == a0
    assert tm.neighbors[a2, 1] == j and tm.neighbors[j, 3] == a2
    b0 = tm.neighbors[j, 0]
    assert tm.nodes[b0].corridor == "B" and tm.neighbors[b0, 2] == j
    assert tm.neighbors[a0, 3] == -1  # west end is a wall
    assert tm.sides[a1, 0] == DOOR and tm.sides[a1, 2] == DOOR
    assert tm.sides[a0, 0] == WALL
    assert tm.sides[j, 0] == OPEN and tm.sides[j, 3] == OPEN and tm.sides[j, 1] == WALL
    room = tm.n_nodes - 1
    assert tm.neighbors[a1, 0] == room and tm.neighbors[room, 2] == a1
    # landmarks of a state: facing east in a1, door left (N) and door right (S)
    assert tm.landmarks(state_index(a1, 1)) == (DOOR, DOOR)
    b1 = tm.neighbors[b0, 0]
    assert tm.landmarks(state_index(b1, 0)) == (DOOR, WALL)  # facing north: west is left


def test_pose_to_state_and_hops():
    tm = l_office()
    assert heading_to_dir(0.0) == 1 and heading_to_dir(np.pi / 2) == 0
    assert heading_to_dir(np.pi) == 3 and heading_to_dir(-np.pi / 2) == 2
    assert heading_to_dir(0.7) == 1 and heading_to_dir(0.9) == 0
    assert tm.state_of_pose((2.5, 1.0, 0.1)) == state_index(1, 1)
    assert tm.node_at((9, 6)) == tm.neighbors[tm.neighbors[tm.neighbors[3, 0], 0], 0]
    assert tm.node_at((2.5, 2.05)) == 1  # inside the door frame: nearest node
    d = tm.hop_distances()
    assert d[0, 3] == 3 and d[0, 0] == 0
    assert d[0, tm.n_nodes - 1] == 2


def test_room_with_unknown_door_is_an_error():
    with pytest.raises(ValueError, match="door"):
        build_topomap([{"name": "A", "rect": (0, 0, 5, 2)}], [], [
            {"name": "R", "rect": (0, 2, 2, 4), "door": "nope"}])
