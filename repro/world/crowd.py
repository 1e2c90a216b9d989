"""Pedestrians: goal-directed walking that avoids other people and walls.

A light social-force model (Helbing and Molnar 1995, simplified): each person's desired
velocity points at its current goal at its preferred speed; exponential repulsion from
nearby people and from wall segments is added (and, if given, from other discs the crowd sees,
such as a robot: ``discs``, avoided like a person of their radius); the result is capped at
1.3 x the preferred speed. pymunk then resolves any remaining contact. A tiny seeded jitter
breaks symmetric deadlocks, so the same seed gives the same crowd.

Two implementations of one step compute the same velocities:

* :func:`crowd_velocities_reference` -- a Python loop over people (the readable reference);
* :func:`crowd_velocities` -- a compiled loop over the repulsion terms
  (:mod:`repro.world.crowd_forces`): every ordered pair of people up to
  :data:`ALL_PAIRS_UP_TO` people, beyond that the pairs within the 2 m cut-off from a
  :class:`scipy.spatial.cKDTree`; every person-wall and person-disc pair; the forces summed
  per person in the reference's order (neighbours by increasing index). The exponentials and
  the dot-product norms are numpy's, so both give the same floating-point numbers (tested
  bit for bit).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymunk
from scipy.spatial import cKDTree

from repro.world.crowd_forces import add_repulsion, repulsion_terms

GOAL_TOLERANCE = 0.3  # m: a goal counts as reached within this distance
PEOPLE_RANGE = 0.5  # m: decay length of person-person repulsion
WALL_RANGE = 0.25  # m: decay length of wall repulsion
PEOPLE_STRENGTH = 1.5
WALL_STRENGTH = 2.0
JITTER = 0.02  # m/s
PEOPLE_CUTOFF = 2.0  # m: people farther apart than this do not repel
WALL_CUTOFF = 1.0  # m: walls farther than this do not repel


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


def _discs(discs) -> tuple[np.ndarray, np.ndarray]:
    """``discs`` = (centres (D, 2), radii (D,)) as arrays, or two empty arrays for None."""
    if discs is None:
        return np.zeros((0, 2)), np.zeros(0)
    c = np.asarray(discs[0], float).reshape(-1, 2)
    r = np.asarray(discs[1], float).reshape(-1)
    if len(c) != len(r):
        raise ValueError(f"discs: {len(c)} centres but {len(r)} radii")
    return c, r


def _wall_ends(segments) -> tuple[np.ndarray, np.ndarray]:
    """Ends (W, 2) x 2 of the walls and closed doors among ``segments``, the surfaces people
    avoid; kept on the segment set (a world builds a new set when a door opens or closes,
    and no set is changed in place), so that each step need not pick them out again."""
    store = getattr(segments, "__dict__", None)
    ends = store.get("_crowd_wall_ends") if store is not None else None
    if ends is None:
        walls = [i for i, k in enumerate(segments.kind) if k in ("wall", "door")]
        ends = (segments.a[walls], segments.b[walls])
        if store is not None:
            store["_crowd_wall_ends"] = ends
    return ends


def _step_inputs(people: list[Person], segments, rng: np.random.Generator, positions=None):
    """Count, positions (n, 2) (read from the bodies unless given), zero output, wall ends
    (W, 2) x 2 and the jitter draw."""
    n = len(people)
    if positions is None:
        pos = np.array([p.body.position for p in people], float).reshape(n, 2)
    else:
        pos = np.asarray(positions, dtype=float)
        if pos.shape != (n, 2):
            raise ValueError(f"positions: ({n}, 2) expected for {n} people, got {pos.shape}")
    jitter = rng.normal(0.0, JITTER, (n, 2))
    return (n, pos, np.zeros((n, 2)), *_wall_ends(segments), jitter)


#: up to this many people, every ordered pair is tested (in the compiled loop; cheaper than
#: building a k-d tree)
ALL_PAIRS_UP_TO = 64
_NO_PAIRS = np.zeros(0, dtype=np.intp)


def crowd_velocities_reference(people: list[Person], segments, rng: np.random.Generator,
                               dt: float, discs=None) -> np.ndarray:
    """Velocities (n, 2) for all people for the next step (loop over people; the reference).

    Parameters
    ----------
    people : the persons; their goal index advances when a goal is reached.
    segments : :class:`repro.world.build.SegmentSet` of walls to avoid (physical kinds only).
    rng : seeded generator for the symmetry-breaking jitter.
    dt : time step (unused by the force model, kept for models that integrate forces).
    discs : optional (centres (D, 2), radii (D,)) of other bodies the people see and avoid
        like a person of that radius (same strength, decay and cut-off), e.g. a robot.
    """
    n, pos, out, wa, wb, jitter = _step_inputs(people, segments, rng)
    dc, dr = _discs(discs)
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
            near = r < PEOPLE_CUTOFF
            if near.any():
                gap = r[near] - p.radius - 0.25
                v += (PEOPLE_STRENGTH * np.exp(-gap / PEOPLE_RANGE)[:, None]
                      * d[near] / np.maximum(r[near], 1e-9)[:, None]).sum(0)
        if len(wa):
            q = _closest_on_segments(np.broadcast_to(pos[i], wa.shape), wa, wb)
            d = pos[i] - q
            r = np.linalg.norm(d, axis=1)
            near = r < WALL_CUTOFF
            if near.any():
                gap = r[near] - p.radius
                v += (WALL_STRENGTH * np.exp(-gap / WALL_RANGE)[:, None]
                      * d[near] / np.maximum(r[near], 1e-9)[:, None]).sum(0)
        if len(dc):
            d = pos[i] - dc
            r = np.linalg.norm(d, axis=1)
            near = r < PEOPLE_CUTOFF
            if near.any():
                gap = r[near] - p.radius - dr[near]
                v += (PEOPLE_STRENGTH * np.exp(-gap / PEOPLE_RANGE)[:, None]
                      * d[near] / np.maximum(r[near], 1e-9)[:, None]).sum(0)
        v += jitter[i]
        s = np.linalg.norm(v)
        cap = 1.3 * p.speed
        out[i] = v * (cap / s) if s > cap else v
    return out


def _norm_rows(v: np.ndarray) -> np.ndarray:
    """||v_i|| for rows v (n, 2), with the same floating-point operations as
    ``np.linalg.norm`` of one 2-vector, ``sqrt(v . v)``: the batched matrix product calls the
    same dot kernel (which may fuse multiply-adds, unlike ``sqrt(x * x + y * y)``)."""
    return np.sqrt(np.matmul(v[:, None, :], v[:, :, None]).reshape(len(v)))


def crowd_velocities(people: list[Person], segments, rng: np.random.Generator,
                     dt: float, discs=None, *, positions=None) -> np.ndarray:
    """Velocities (n, 2) for all people for the next step, the repulsion terms compiled.

    The same model and floating-point operations as :func:`crowd_velocities_reference`
    (desired velocity towards the goal, exponential repulsion from people within
    ``PEOPLE_CUTOFF`` and from walls within ``WALL_CUTOFF``, jitter, speed cap), the terms
    found and summed by :func:`repro.world.crowd_forces.repulsion_terms` and
    :func:`~repro.world.crowd_forces.add_repulsion`, with the person pairs of a large crowd
    from a k-d tree: cost O(n log n + pairs) beyond :data:`ALL_PAIRS_UP_TO` people.

    Parameters are those of :func:`crowd_velocities_reference`; ``rng`` is drawn from once,
    (n, 2) normals, as there. ``positions`` (n, 2): the people's body positions, when the
    caller has read them already (:meth:`repro.world.World.people_xy`).
    """
    n, pos, out, wa, wb, jitter = _step_inputs(people, segments, rng, positions)
    dc, dr = _discs(discs)
    active = []
    for i, p in enumerate(people):
        if p.override is not None:
            out[i] = p.override
        elif not (p.standing or not p.goals):
            active.append(i)
    act = np.array(active, dtype=np.intp)
    if not len(act):
        return out
    radius = np.array([people[i].radius for i in act])
    speed = np.array([people[i].speed for i in act])
    goal = np.array([people[i].goals[people[i].goal_index] for i in act], float).reshape(-1, 2)
    to_goal = goal - pos[act]
    dist = _norm_rows(to_goal)
    reached = np.flatnonzero(dist < GOAL_TOLERANCE)
    for k in reached:
        p = people[act[k]]
        p.goal_index = (p.goal_index + 1) % len(p.goals)
        goal[k] = p.goal
    if len(reached):
        to_goal[reached] = goal[reached] - pos[act[reached]]
        dist[reached] = _norm_rows(to_goal[reached])
    v = speed[:, None] * to_goal / np.maximum(dist, 1e-9)[:, None]
    slot = np.full(n, -1, dtype=np.intp)  # person index -> row in ``act``
    slot[act] = np.arange(len(act))
    if n <= ALL_PAIRS_UP_TO:  # every ordered pair, by receiver then source (in the loop)
        recv = src = _NO_PAIRS
    else:
        # the tree's radius is slightly generous; the reference's strict test follows
        pairs = cKDTree(pos).query_pairs(PEOPLE_CUTOFF * (1 + 1e-9) + 1e-12,
                                         output_type="ndarray")
        recv = np.concatenate([pairs[:, 0], pairs[:, 1]])
        src = np.concatenate([pairs[:, 1], pairs[:, 0]])
        order = np.lexsort((src, recv))  # by receiver, then source: the reference's order
        recv, src = recv[order], src[order]
    d, r, arg, rows, n_people, n_walls = repulsion_terms(
        pos, act, slot, radius, recv, src, n <= ALL_PAIRS_UP_TO, wa, wb, dc, dr,
        PEOPLE_CUTOFF, PEOPLE_RANGE, WALL_CUTOFF, WALL_RANGE)
    add_repulsion(v, d, r, np.exp(arg), rows, n_people, n_walls, PEOPLE_STRENGTH,
                  WALL_STRENGTH, jitter[act])
    s = _norm_rows(v)
    cap = 1.3 * speed
    over = s > cap
    v[over] *= (cap[over] / s[over])[:, None]
    out[act] = v
    return out
