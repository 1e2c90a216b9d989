"""Pedestrians: goal-directed walking that avoids other people and walls.

A light social-force model (Helbing and Molnar 1995, simplified): each person's desired
velocity points at its current goal at its preferred speed; exponential repulsion from
nearby people and from wall segments is added; the result is capped at 1.3 x the preferred
speed. pymunk then resolves any remaining contact. A tiny seeded jitter breaks symmetric
deadlocks, so the same seed gives the same crowd.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymunk

GOAL_TOLERANCE = 0.3  # m: a goal counts as reached within this distance
PEOPLE_RANGE = 0.5  # m: decay length of person-person repulsion
WALL_RANGE = 0.25  # m: decay length of wall repulsion
PEOPLE_STRENGTH = 1.5
WALL_STRENGTH = 2.0
JITTER = 0.02  # m/s


@dataclass
class Person:
    """A pedestrian: a dynamic pymunk circle walking through its goals in a loop."""

    name: str
    body: pymunk.Body
    shape: pymunk.Circle
    radius: float
    speed: float
    goals: list[np.ndarray] = field(default_factory=list)
    standing: bool = False
    color: tuple[int, int, int] = (60, 60, 140)
    height: float = 1.75
    goal_index: int = 0
    override: np.ndarray | None = None  # a velocity imposed by a scenario (e.g. a guide)

    @property
    def position(self) -> np.ndarray:
        return np.array(self.body.position)

    @property
    def velocity(self) -> np.ndarray:
        return np.array(self.body.velocity)

    @property
    def goal(self) -> np.ndarray | None:
        return self.goals[self.goal_index] if self.goals else None


def _closest_on_segments(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                              1e-12), 0, 1)
    return a + t[:, None] * ab


def crowd_velocities(people: list[Person], segments, rng: np.random.Generator,
                     dt: float) -> np.ndarray:
    """Velocities (n, 2) for all people for the next step.

    Parameters
    ----------
    people : the persons; their goal index advances when a goal is reached.
    segments : :class:`repro.world.build.SegmentSet` of walls to avoid (physical kinds only).
    rng : seeded generator for the symmetry-breaking jitter.
    dt : time step (unused by the force model, kept for models that integrate forces).
    """
    n = len(people)
    pos = np.array([p.body.position for p in people], float).reshape(n, 2)
    out = np.zeros((n, 2))
    walls = [i for i, k in enumerate(segments.kind) if k in ("wall", "door")]
    wa, wb = segments.a[walls], segments.b[walls]
    jitter = rng.normal(0.0, JITTER, (n, 2))
    for i, p in enumerate(people):
        if p.override is not None:
            out[i] = p.override
            continue
        if p.standing or not p.goals:
            out[i] = 0.0
            continue
        to_goal = p.goal - pos[i]
        dist = np.linalg.norm(to_goal)
        if dist < GOAL_TOLERANCE:
            p.goal_index = (p.goal_index + 1) % len(p.goals)
            to_goal = p.goal - pos[i]
            dist = np.linalg.norm(to_goal)
        v = p.speed * to_goal / max(dist, 1e-9)
        d = pos[i] - np.delete(pos, i, axis=0)
        if len(d):
            r = np.linalg.norm(d, axis=1)
            near = r < 2.0
            if near.any():
                gap = r[near] - p.radius - 0.25
                v += (PEOPLE_STRENGTH * np.exp(-gap / PEOPLE_RANGE)[:, None]
                      * d[near] / np.maximum(r[near], 1e-9)[:, None]).sum(0)
        if len(wa):
            q = _closest_on_segments(np.broadcast_to(pos[i], wa.shape), wa, wb)
            d = pos[i] - q
            r = np.linalg.norm(d, axis=1)
            near = r < 1.0
            if near.any():
                gap = r[near] - p.radius
                v += (WALL_STRENGTH * np.exp(-gap / WALL_RANGE)[:, None]
                      * d[near] / np.maximum(r[near], 1e-9)[:, None]).sum(0)
        v += jitter[i]
        s = np.linalg.norm(v)
        cap = 1.3 * p.speed
        out[i] = v * (cap / s) if s > cap else v
    return out
