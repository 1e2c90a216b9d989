"""M-F5/F6 count only the renders of corridor and junction states: corridor_renders reads the
node of each labelled state (four orientations per node) and leaves the rooms out."""

from __future__ import annotations

import types

from repro.experiments.martin.analysis import corridor_renders


def test_corridor_renders_leave_out_the_rooms():
    nodes = [types.SimpleNamespace(kind=k) for k in ("corridor", "room", "junction")]
    data = {"topomap": types.SimpleNamespace(nodes=nodes),
            "state": [0, 3, 4, 7, 8, 11, 5]}  # state // 4 is the node
    assert corridor_renders(data).tolist() == [True, True, False, False, True, True, False]
