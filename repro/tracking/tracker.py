"""Track management on top of a scan-to-scan correspondence rule.

Faithful to the paper's behaviour (section 6): there is no motion prediction and no coasting.
A new object without a correspondent starts a new track; an old object without a correspondent
ends its track, so an object hidden for a single scan is lost.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from repro.tracking.association import cost_matrix, flow_assign, greedy_assign
from repro.tracking.segmentation import ScanObjects

__all__ = ["Track", "Tracker"]


@dataclass
class Track:
    """One tracked object: its id, the times and centres of gravity it was seen at."""

    id: int
    t: list = field(default_factory=list)
    cog: list = field(default_factory=list)
    extent: list = field(default_factory=list)
    alive: bool = True

    def velocity(self, k: int = 3) -> np.ndarray:
        """Velocity estimate from the last ``k`` positions (finite difference; 0 if unknown)."""
        if len(self.t) < 2:
            return np.zeros(2)
        k = min(k, len(self.t) - 1)
        dt = self.t[-1] - self.t[-1 - k]
        if dt <= 0:
            return np.zeros(2)
        return (np.asarray(self.cog[-1]) - np.asarray(self.cog[-1 - k])) / dt

    @property
    def position(self) -> np.ndarray:
        return np.asarray(self.cog[-1])

    def __len__(self) -> int:
        return len(self.t)


class Tracker:
    """Multiple-object tracker.

    Parameters
    ----------
    method : {"flow", "greedy", "greedy_global"}
        Correspondence rule: minimum-cost maximum flow (:func:`flow_assign`) or the greedy
        nearest-neighbour baseline (:func:`greedy_assign`).
    gate : float
        Local-search radius (m) between successive scans.
    """

    def __init__(self, method: str = "flow", gate: float = 1.0):
        if method not in ("flow", "greedy", "greedy_global"):
            raise ValueError(f"unknown tracker method {method!r}")
        if not gate > 0:
            raise ValueError(f"gate must be > 0, got {gate}")
        self.method = method
        self.gate = float(gate)
        self.tracks: dict[int, Track] = {}
        self._next_id = 0
        self._prev_ids = np.zeros(0, dtype=int)
        self._prev_cog = np.zeros((0, 2))
        self.n_cycles = 0

    def _assign(self, old, new):
        cost = cost_matrix(old, new)
        if self.method == "flow":
            return flow_assign(old, new, self.gate, cost=cost)
        order = "sequential" if self.method == "greedy" else "global"
        return greedy_assign(old, new, self.gate, order=order, cost=cost)

    def update(self, objects: ScanObjects, t: float) -> np.ndarray:
        """Associate the objects of a new scan with the current tracks.

        Returns
        -------
        ids : (m,) int array
            Track id of every object of ``objects`` (new ids for unmatched objects).
        """
        new = objects.cog
        m = new.shape[0]
        rows, cols = self._assign(self._prev_cog, new)
        ids = np.full(m, -1, dtype=int)
        ids[cols] = self._prev_ids[rows]
        matched_old = set(self._prev_ids[rows].tolist())
        for tid in self._prev_ids.tolist():
            if tid not in matched_old:
                self.tracks[tid].alive = False
        for j in range(m):
            if ids[j] < 0:
                ids[j] = self._next_id
                self.tracks[self._next_id] = Track(self._next_id)
                self._next_id += 1
            tr = self.tracks[int(ids[j])]
            tr.t.append(float(t))
            tr.cog.append(new[j].copy())
            tr.extent.append(float(objects.extent[j]))
        self._prev_ids = ids
        self._prev_cog = new.copy()
        self.n_cycles += 1
        return ids

    def alive_tracks(self) -> list[Track]:
        return [self.tracks[int(i)] for i in self._prev_ids]
