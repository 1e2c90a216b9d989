"""Detection of deliberate obstructions (Kluge 2002, section 4.1).

A supervised area in front of the robot represents the space it needs for its next motion
steps.  A tracked object is *blocking* if it is inside the area and does not move at a
sufficient speed in the robot's desired direction.  Each object has three counters:

1. the number of entrances into the supervised area (transitions non-blocking -> blocking),
2. the duration of the current blocking (time since the last entrance, while blocking),
3. the overall duration of blocking.

If any counter exceeds its threshold the object is *obstructing*.  Following a dynamic window
approach the counters forget blockings older than ``window`` seconds.  Each time the same object
is found obstructing the response escalates: inform, then stop and ask, then give up.

Thresholds, area size and window length are not given in the surviving text; the defaults are
our choices (see the notebook's reconstruction cell).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ObstructionParams", "ObstructionEvent", "ObstructionMonitor", "RESPONSES"]

RESPONSES = ("inform", "stop_and_ask", "give_up")


@dataclass(frozen=True)
class ObstructionParams:
    area_length: float = 1.5  # m ahead of the robot centre
    area_width: float = 1.2  # m
    v_pass: float = 0.3  # m/s: speed along the desired direction that is "sufficient"
    max_entries: int = 3  # counter 1 threshold
    max_current: float = 4.0  # s, counter 2 threshold
    max_overall: float = 8.0  # s, counter 3 threshold
    window: float = 30.0  # s, forgetting window of counters 1 and 3


@dataclass
class _State:
    blocking: bool = False
    start: float = 0.0
    entries: list = field(default_factory=list)
    intervals: list = field(default_factory=list)  # closed blocking intervals (t0, t1)
    level: int = 0


@dataclass(frozen=True)
class ObstructionEvent:
    t: float
    object_id: int
    counter: str  # "entries" | "current" | "overall"
    level: int
    response: str


class ObstructionMonitor:
    """Per-object counters and the escalating response of section 4.1."""

    def __init__(self, params: ObstructionParams | None = None):
        self.p = params or ObstructionParams()
        self.state: dict[int, _State] = {}
        self.events: list[ObstructionEvent] = []

    def in_area(self, robot_pose, pos) -> np.ndarray:
        """Whether points ``pos`` (k, 2) lie in the supervised rectangle in front of the robot."""
        x, y, th = (float(v) for v in robot_pose)
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        c, s = np.cos(th), np.sin(th)
        dx = pos[:, 0] - x
        dy = pos[:, 1] - y
        fx = c * dx + s * dy
        fy = -s * dx + c * dy
        return (fx >= 0) & (fx <= self.p.area_length) & (np.abs(fy) <= self.p.area_width / 2)

    def counters(self, object_id: int, t: float) -> tuple[int, float, float]:
        """(entrances, current blocking time, overall blocking time) within the window."""
        st = self.state.get(object_id)
        if st is None:
            return 0, 0.0, 0.0
        lo = t - self.p.window
        n = sum(1 for e in st.entries if e >= lo)
        cur = t - st.start if st.blocking else 0.0
        tot = sum(max(0.0, b - max(a, lo)) for a, b in st.intervals)
        if st.blocking:
            tot += t - max(st.start, lo)
        return n, cur, tot

    def update(self, t: float, robot_pose, desired_dir, ids, pos, vel) -> list[ObstructionEvent]:
        """Advance the counters with the tracked objects of one cycle.

        Parameters
        ----------
        t : time (s); robot_pose : (x, y, theta)
        desired_dir : (2,) direction the robot wants to move in (normalised here; a zero
            vector means the robot's heading)
        ids : (k,) track ids; pos, vel : (k, 2) their positions and velocities
        Objects absent from ``ids`` are non-blocking.
        """
        d = np.asarray(desired_dir, dtype=float)
        nd = np.linalg.norm(d)
        d = d / nd if nd > 0 else np.array([np.cos(robot_pose[2]), np.sin(robot_pose[2])])
        ids = [int(i) for i in np.asarray(ids).ravel()]
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        vel = np.asarray(vel, dtype=float).reshape(-1, 2)
        inside = self.in_area(robot_pose, pos) if ids else np.zeros(0, dtype=bool)
        slow = (vel @ d < self.p.v_pass) if ids else np.zeros(0, dtype=bool)
        blocking_now = dict(zip(ids, (inside & slow).tolist(), strict=True))
        new_events = []
        for oid in set(self.state) | set(ids):
            st = self.state.setdefault(oid, _State())
            b = blocking_now.get(oid, False)
            if b and not st.blocking:
                st.blocking, st.start = True, t
                st.entries.append(t)
            elif not b and st.blocking:
                st.blocking = False
                st.intervals.append((st.start, t))
            lo = t - self.p.window
            st.entries = [e for e in st.entries if e >= lo]
            st.intervals = [(a, b2) for a, b2 in st.intervals if b2 >= lo]
            n, cur, tot = self.counters(oid, t)
            which = None
            if n >= self.p.max_entries:
                which = "entries"
            elif cur >= self.p.max_current:
                which = "current"
            elif tot >= self.p.max_overall:
                which = "overall"
            if which is not None:
                st.level += 1
                ev = ObstructionEvent(
                    t, oid, which, st.level, RESPONSES[min(st.level, len(RESPONSES)) - 1]
                )
                new_events.append(ev)
                # the response consumes the evidence: counting starts afresh
                st.entries.clear()
                st.intervals.clear()
                st.start = t
            if not st.blocking and not st.entries and not st.intervals and st.level == 0:
                del self.state[oid]
        new_events.sort(key=lambda e: e.object_id)
        self.events.extend(new_events)
        return new_events
