"""Topological map of an office: corridors and rooms split into nodes (Martín et al., sec 3.1).

"Nodes are defined as places with similar characteristics": a stretch of corridor with the
same landmarks on both sides (wall, door, or an opening into another corridor) is one node,
a corridor crossing is one node, and a room is one node. Each node gives four states
(N, E, S, W): node ``k`` -> states ``4k .. 4k+3`` (see :mod:`repro.estimation.markov`).

:func:`build_topomap` derives the nodes from axis-aligned corridor rectangles, door segments on
the corridor walls and room rectangles; it is the "translate a metric map into the stated
representation" step of the paper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import shortest_path

from repro.estimation.markov import DIR_VECTORS, N_DIRS, state_index

WALL, DOOR, OPEN = 0, 1, 2
LANDMARK_NAMES = ("wall", "door", "open")


@dataclass
class Node:
    """One node: an axis-aligned rectangle ``(x0, y0, x1, y1)`` of corridor or room."""

    index: int
    kind: str  # "corridor", "junction" or "room"
    rect: tuple[float, float, float, float]
    name: str
    corridor: str | None = None

    @property
    def center(self) -> np.ndarray:
        x0, y0, x1, y1 = self.rect
        return np.array([(x0 + x1) / 2, (y0 + y1) / 2])


@dataclass
class TopoMap:
    """Nodes, the forward-neighbour table and the side landmarks of every state.

    Attributes
    ----------
    nodes : list of Node
    neighbors : (K, 4) int array
        node reached going forward in direction N, E, S, W, or -1 (wall).
    sides : (K, 4) int array
        landmark on the N, E, S, W side of each node (WALL, DOOR or OPEN).
    side_doors : (K, 4) object array
        door name on that side (or None).
    """

    nodes: list[Node]
    neighbors: np.ndarray
    sides: np.ndarray
    side_doors: np.ndarray

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_states(self) -> int:
        return N_DIRS * len(self.nodes)

    def landmarks(self, state: int) -> tuple[int, int]:
        """Expected (left, right) landmark of a state from the map (WALL/DOOR/OPEN)."""
        k, d = divmod(int(state), N_DIRS)
        return int(self.sides[k, (d - 1) % N_DIRS]), int(self.sides[k, (d + 1) % N_DIRS])

    def node_at(self, xy) -> int:
        """Node containing point ``xy``; the nearest node if it lies in none (e.g. in a wall)."""
        x, y = float(xy[0]), float(xy[1])
        best, best_d = -1, np.inf
        for n in self.nodes:
            x0, y0, x1, y1 = n.rect
            dx = max(x0 - x, 0.0, x - x1)
            dy = max(y0 - y, 0.0, y - y1)
            d = np.hypot(dx, dy)
            if d == 0.0:
                # prefer corridor/junction over room on shared boundaries
                if n.kind != "room":
                    return n.index
            if d < best_d:
                best, best_d = n.index, d
        return best

    def state_of_pose(self, pose) -> int:
        """Ground-truth state of a metric pose: node containing it, heading rounded to N/E/S/W."""
        k = self.node_at(pose[:2])
        return int(state_index(k, heading_to_dir(pose[2])))

    def hop_distances(self) -> np.ndarray:
        """(K, K) number of nodes to traverse between two nodes (the paper's error metric)."""
        rows, cols = np.nonzero(self.neighbors >= 0)
        adj = sp.coo_matrix(
            (np.ones(rows.size), (rows, self.neighbors[rows, cols])),
            shape=(self.n_nodes, self.n_nodes),
        ).tocsr()
        d = shortest_path(adj, directed=False, unweighted=True)
        return d


def heading_to_dir(theta: float) -> int:
    """Compass direction (0 N, 1 E, 2 S, 3 W) nearest to heading ``theta`` (rad, from +x CCW)."""
    # N = pi/2, E = 0, S = -pi/2, W = pi: dir = round((pi/2 - theta) / (pi/2)) mod 4
    return int(np.round((np.pi / 2 - float(theta)) / (np.pi / 2))) % N_DIRS


def dir_to_heading(d: int) -> float:
    """Heading (rad) of compass direction ``d``."""
    return float(np.arctan2(DIR_VECTORS[d][1], DIR_VECTORS[d][0]))


def _axis(rect) -> int:
    x0, y0, x1, y1 = rect
    return 0 if (x1 - x0) >= (y1 - y0) else 1


def _overlap(r1, r2, tol=1e-9):
    x0, y0 = max(r1[0], r2[0]), max(r1[1], r2[1])
    x1, y1 = min(r1[2], r2[2]), min(r1[3], r2[3])
    if x1 - x0 > tol and y1 - y0 > tol:
        return (x0, y0, x1, y1)
    return None


def build_topomap(
    corridors: list[dict],
    doors: list[tuple[str, tuple[float, float], tuple[float, float]]],
    rooms: list[dict] = (),
    tol: float = 0.05,
) -> TopoMap:
    """Split corridors into nodes of constant side landmarks, add junctions and rooms.

    Parameters
    ----------
    corridors : list of dict
        ``{"name", "rect": (x0, y0, x1, y1)}``, axis-aligned; the long side is the axis.
    doors : list of (name, a, b)
        door segments; a door lying on a corridor's long wall marks a DOOR side.
    rooms : list of dict
        ``{"name", "rect", "door"}``; the room is one node connected through its door to the
        corridor node the door opens onto.
    tol : float
        distance (m) within which a door counts as lying on a wall line.

    Returns
    -------
    TopoMap
    """
    cors = [dict(c, rect=tuple(float(v) for v in c["rect"])) for c in corridors]
    if not cors:
        raise ValueError("build_topomap: no corridors")
    door_list = [(n, np.asarray(a, float), np.asarray(b, float)) for n, a, b in doors]
    nodes: list[Node] = []
    junction_of: dict[tuple[float, ...], int] = {}
    # per corridor: ordered list of (lo, hi, node index)
    chains: list[list[tuple[float, float, int]]] = []
    door_side: dict[str, tuple[int, int]] = {}  # door name -> (node, direction)

    for ci, c in enumerate(cors):
        ax = _axis(c["rect"])
        lo_c, hi_c = c["rect"][ax], c["rect"][ax + 2]
        cuts = {lo_c, hi_c}
        juncs = []
        for cj, o in enumerate(cors):
            if cj == ci:
                continue
            ov = _overlap(c["rect"], o["rect"])
            if ov is not None:
                juncs.append(ov)
                cuts.update((ov[ax], ov[ax + 2]))
        # doors on the two long walls of this corridor
        perp = 1 - ax
        walls = {0: c["rect"][perp], 1: c["rect"][perp + 2]}  # low side, high side
        cdoors = []
        for name, a, b in door_list:
            for side, coord in walls.items():
                if abs(a[perp] - coord) < tol and abs(b[perp] - coord) < tol:
                    s0, s1 = sorted((a[ax], b[ax]))
                    if s1 > lo_c + tol and s0 < hi_c - tol:
                        cdoors.append((name, side, max(s0, lo_c), min(s1, hi_c)))
                        cuts.update((max(s0, lo_c), min(s1, hi_c)))
        cuts = sorted(cuts)
        # merge cuts closer than tol
        merged = [cuts[0]]
        for v in cuts[1:]:
            if v - merged[-1] > tol:
                merged.append(v)
        chain = []
        for lo, hi in zip(merged[:-1], merged[1:], strict=True):
            mid = 0.5 * (lo + hi)
            rect = list(c["rect"])
            rect[ax], rect[ax + 2] = lo, hi
            rect = tuple(float(v) for v in rect)
            jr = next((j for j in juncs if j[ax] - tol <= mid <= j[ax + 2] + tol), None)
            if jr is not None:
                key = tuple(round(v, 3) for v in jr)
                if key not in junction_of:
                    junction_of[key] = len(nodes)
                    nodes.append(Node(len(nodes), "junction", jr, f"J{len(junction_of)}"))
                chain.append((lo, hi, junction_of[key]))
                continue
            k = len(nodes)
            nodes.append(Node(k, "corridor", rect, f"{c['name']}{len(chain)}", c["name"]))
            chain.append((lo, hi, k))
        chains.append(chain)
        for name, side, s0, s1 in cdoors:
            mid = 0.5 * (s0 + s1)
            for lo, hi, k in chain:
                if lo - tol <= mid <= hi + tol:
                    d = (2 if side == 0 else 0) if ax == 0 else (3 if side == 0 else 1)
                    door_side[name] = (k, d)
                    break

    n = len(nodes) + len(rooms)
    nb = -np.ones((n, N_DIRS), dtype=int)
    sides = np.full((n, N_DIRS), WALL, dtype=int)
    side_doors = np.full((n, N_DIRS), None, dtype=object)

    for ci, c in enumerate(cors):
        ax = _axis(c["rect"])
        fwd, back = (1, 3) if ax == 0 else (0, 2)  # increasing coordinate: E (x) or N (y)
        chain = chains[ci]
        for (_, _, k1), (_, _, k2) in zip(chain[:-1], chain[1:], strict=True):
            nb[k1, fwd] = k2
            nb[k2, back] = k1
    # along a corridor (and at a crossing) a side is open where the way continues, a wall
    # where it ends; seen from a state facing across the corridor these are its left/right
    for k, node in enumerate(nodes):
        if node.kind in ("junction", "corridor"):
            for d in range(N_DIRS):
                if nb[k, d] >= 0:
                    sides[k, d] = OPEN
    for name, (k, d) in door_side.items():
        sides[k, d] = DOOR
        side_doors[k, d] = name

    for ri, r in enumerate(rooms):
        k = len(nodes)
        nodes.append(Node(k, "room", tuple(float(v) for v in r["rect"]), r["name"]))
        door = r.get("door")
        if door is None or door not in door_side:
            raise ValueError(f"room {r['name']}: door {door!r} is not on any corridor wall")
        kc, d = door_side[door]
        nb[kc, d] = k
        nb[k, (d + 2) % N_DIRS] = kc
        sides[k, (d + 2) % N_DIRS] = DOOR
        side_doors[k, (d + 2) % N_DIRS] = door
        _ = ri
    return TopoMap(nodes=nodes, neighbors=nb, sides=sides, side_doors=side_doors)
