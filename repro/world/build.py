"""Build a pymunk world from a validated spec, and step it at a fixed time step."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pymunk
import pymunk.batch

from repro.world.crowd import Person, crowd_velocities
from repro.world.spec import (
    COORD_MAX,
    HEIGHT_MAX,
    RADIUS_MAX,
    SPEED_MAX,
    gc_paused,
    load_spec,
    validate_object,
    validate_spec,
)

DOOR_FRAME = 0.06  # m; the frame posts stay visible when a door is open
#: what World.people_xy reads of every body: its id (int buffer) and position (float
#: buffer, x y per body: pymunk.batch.get_body_layout gives offset 0, stride 2 for these)
_BATCH_FIELDS = pymunk.batch.BodyFields.BODY_ID | pymunk.batch.BodyFields.POSITION
_SET_VELOCITY = pymunk.Body.velocity.fset


@dataclass(frozen=True)
class SegmentSet:
    """Vertical wall-like surfaces: segment a-b on the floor, spanning [bottom, height]."""

    a: np.ndarray
    b: np.ndarray
    color: np.ndarray
    height: np.ndarray
    bottom: np.ndarray
    texture: list[str]
    kind: list[str]
    name: list[str]

    def __len__(self) -> int:
        return len(self.a)


@dataclass(frozen=True)
class CircleSet:
    """Vertical cylinders (people, pillars, round objects)."""

    center: np.ndarray
    radius: np.ndarray
    color: np.ndarray
    height: np.ndarray
    bottom: np.ndarray
    kind: list[str]
    name: list[str]

    def __len__(self) -> int:
        return len(self.center)


@dataclass
class Door:
    name: str
    a: np.ndarray
    b: np.ndarray
    color: tuple[int, int, int]
    is_open: bool
    height: float
    shape: pymunk.Segment = field(repr=False)


def _box_corners(center, size, angle) -> np.ndarray:
    w, d = size[0] / 2, size[1] / 2
    local = np.array([[-w, -d], [w, -d], [w, d], [-w, d]])
    c, s = math.cos(angle), math.sin(angle)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(center)


def _check_person(start, goals, radius, speed, standing, height, name) -> None:
    """One-line ValueError for an argument of :meth:`World.add_person` out of bounds."""
    def point(value, arg):
        try:
            p = np.asarray(value, dtype=float) if not isinstance(value, str | bytes) else None
        except (TypeError, ValueError):
            p = None
        if p is None or p.shape != (2,) or not np.all(np.isfinite(p)) or np.any(
                np.abs(p) > COORD_MAX):
            raise ValueError(f"add_person: {arg}: expected (x, y), finite, "
                             f"|v| <= {COORD_MAX:g} m, got {value!r}")

    point(start, "start")
    for j, g in enumerate(goals):
        point(g, f"goals[{j}]")
    for arg, value, lo, hi in (("radius", radius, 0.0, RADIUS_MAX),
                               ("speed", speed, 0.0, SPEED_MAX),
                               ("height", height, 0.0, HEIGHT_MAX)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (
                lo <= value <= hi) or (arg != "speed" and value == 0):
            raise ValueError(f"add_person: {arg}: expected a number in "
                             f"{'[' if arg == 'speed' else '('}{lo:g}, {hi:g}], got {value!r}")
    if not isinstance(standing, bool | np.bool_):
        raise ValueError(f"add_person: standing: expected True or False, got {standing!r}")
    if not isinstance(name, str) or not name.isprintable():
        raise ValueError(f"add_person: name: expected a printable string, got {name!r}")


class World:
    """A 2-D pymunk world with vertical extent for rendering.

    Static geometry (walls, closed doors, boxes) is kept both as pymunk shapes (for physics
    and for :func:`repro.sensors.raycast.cast_rays_pymunk`) and as numpy arrays for the
    vectorised sensors; posters and door frames are drawn only (no pymunk shape). People are
    dynamic pymunk circles driven by :mod:`repro.world.crowd`. The world advances only through
    :meth:`step`, at the fixed time step ``dt``.

    The pymunk space is filled lazily: shapes and bodies are created at once, but adding them
    to (and removing them from) :attr:`space` is queued and replayed, in the same order, the
    first time the space is used (a physics step, a pymunk ray query, or any access to
    ``world.space``). Loading or checking a world with many walls therefore does not pay for
    pymunk's spatial index, and a world that is stepped gets exactly the sequence of
    ``Space.add``/``Space.remove`` calls it would have had without the queue.
    """

    def __init__(self, spec: dict, seed: int | None = None):
        with gc_paused():
            self._build(spec, seed)

    def _build(self, spec: dict, seed: int | None) -> None:
        self.spec = spec
        self.name = spec["name"]
        self.dt = spec["dt"]
        self.ceiling_height = spec["ceiling_height"]
        self.light_radius = spec["light_radius"]
        self.floor_color = np.array(spec["floor_color"], np.uint8)
        self.ceiling_color = np.array(spec["ceiling_color"], np.uint8)
        self.rng = np.random.default_rng(spec["seed"] if seed is None else seed)
        self.time = 0.0
        self.steps = 0
        self._space = pymunk.Space()
        self._space.gravity = (0.0, 0.0)
        self._space.damping = 1.0
        self._pending: list[tuple[bool, tuple]] | None = []  # (add?, objects), in call order
        self._static_rows: list[dict] = []
        self._circle_rows: list[dict] = []
        body = self._space.static_body
        for w in spec["walls"]:
            self._add_static_segment(w, body)
        for p in spec["posters"]:
            # posters hang on walls: no physics, rendered slightly in front of the wall
            self._static_rows.append(dict(p, physical=False))
        self.doors: list[Door] = []
        for d in spec["doors"]:
            self._add_door(d, body)
        self.objects: dict[str, dict] = {}
        for o in spec["objects"]:
            self._add_object(o)
        self.lights = np.array(spec["lights"], float).reshape(-1, 2)
        self.people: list[Person] = []
        #: other bodies the crowd steers around, as (pymunk body, radius): e.g. a robot that
        #: the pedestrians see (repro.world.crowd, ``discs``); empty: people avoid only each
        #: other and the walls
        self.crowd_avoids: list[tuple[pymunk.Body, float]] = []
        for p in spec["people"]:
            self.add_person(p["start"], p["goals"], radius=p["radius"], speed=p["speed"],
                            name=p["name"], standing=p["standing"], color=p["color"],
                            height=p["height"])
        self.map_points = self._make_map_points(spec["map_points"])
        self._segments_cache: SegmentSet | None = None
        self._circles_static: tuple | None = None  # circles() less the people's positions
        self._batch = pymunk.batch.Buffer()
        self._batch_rows: tuple[np.ndarray, np.ndarray] | None = None  # (space's ids, rows)

    # ----------------------------------------------------------------- pymunk space
    @property
    def space(self) -> pymunk.Space:
        """The pymunk space; queued additions and removals are applied on first access."""
        if self._pending is not None:
            pending, self._pending = self._pending, None
            for add, objs in pending:
                if add:
                    self._space.add(*objs)
                else:
                    self._space.remove(*objs)
        return self._space

    def _space_add(self, *objs) -> None:
        if self._pending is None:
            self._space.add(*objs)
        else:
            self._pending.append((True, objs))

    def _space_remove(self, *objs) -> None:
        if self._pending is None:
            self._space.remove(*objs)
        else:
            self._pending.append((False, objs))

    # ----------------------------------------------------------------- construction
    def _add_static_segment(self, w: dict, body) -> None:
        shape = pymunk.Segment(body, tuple(w["a"]), tuple(w["b"]), 0.0)
        shape.friction = 0.5
        self._space_add(shape)
        self._static_rows.append(dict(w, physical=True))

    def _add_door(self, d: dict, body) -> None:
        a, b = np.array(d["a"]), np.array(d["b"])
        u = (b - a) / np.linalg.norm(b - a)
        shape = pymunk.Segment(body, tuple(a), tuple(b), 0.0)
        door = Door(d["name"], a, b, tuple(d["color"]), d["open"], d["height"], shape)
        if not door.is_open:
            self._space_add(shape)
        self.doors.append(door)
        # frame posts, always present, in the door colour
        for p0, p1 in ((a, a + u * DOOR_FRAME), (b - u * DOOR_FRAME, b)):
            self._static_rows.append({
                "a": list(p0), "b": list(p1), "color": list(d["color"]), "height": d["height"],
                "bottom": 0.0, "texture": "plain", "kind": "door_frame",
                "name": f"{d['name']}.frame", "physical": False,
            })

    def add_object(self, o: dict) -> None:
        """Add a desk object, table, pillar or box (a spec ``objects`` entry) to the world.

        The entry is validated like one in a spec file (types, bounds, kind), and its name
        (and its faces' names) must differ from every other name in the world.
        """
        self._add_object(validate_object(o, self._names(), source="add_object"))

    def _add_object(self, o: dict) -> None:
        body = self._space.static_body
        if o["shape"] == "circle":
            shape = pymunk.Circle(body, o["radius"], tuple(o["center"]))
        else:
            corners = _box_corners(o["center"], o["size"], o["angle"])
            shape = pymunk.Poly(body, [tuple(p) for p in corners])
        self._space_add(shape)
        self.objects[o["name"]] = dict(o, body_shape=shape)
        self._segments_cache = None
        self._circles_static = None

    def _names(self, skip: str | None = None) -> set[str]:
        """Every name in use (surfaces, doors, objects and their faces, people)."""
        names = {r["name"] for r in self._static_rows} | {d.name for d in self.doors}
        names |= {p.name for p in self.people}
        for n, o in self.objects.items():
            if n != skip:
                names.add(n)
                if o["shape"] == "box":
                    names.update(f"{n}.{j}" for j in range(4))
        return names

    def move_object(self, name: str, center, angle: float | None = None) -> None:
        """Move a movable object (e.g. desk items between training and test runs).

        ``center`` (and ``angle``) obey the spec's bounds; on any error the object stays.
        """
        if name not in self.objects:
            raise KeyError(f"no object named {name!r}; objects: {sorted(self.objects)}")
        old = self.objects[name]
        if not old["movable"]:
            raise ValueError(f"object {name!r} is not movable (set \"movable\": true in the spec)")
        o = {k: v for k, v in old.items() if k != "body_shape"}
        o["center"] = list(center) if isinstance(center, np.ndarray) else center
        if angle is not None:
            o["angle"] = angle
        o = validate_object(o, self._names(skip=name), source="move_object")
        del self.objects[name]
        self._space_remove(old["body_shape"])
        self._add_object(o)

    def add_person(self, start, goals=(), *, radius: float = 0.25, speed: float = 1.2,
                   name: str | None = None, standing: bool = False, color=(60, 60, 140),
                   height: float = 1.75) -> Person:
        """Add a pedestrian: a dynamic pymunk circle walking through ``goals`` in turn.

        The arguments obey the bounds of a spec's ``people`` entries (see
        :mod:`repro.world.spec`); the name must differ from every person's and object's.
        """
        name = name or f"person{len(self.people)}"
        _check_person(start, goals, radius, speed, standing, height, name)
        if any(p.name == name for p in self.people) or name in self.objects:
            raise ValueError(f"add_person: name: duplicate name {name!r}")
        body = pymunk.Body(mass=70.0, moment=float("inf"))
        body.position = (float(start[0]), float(start[1]))
        shape = pymunk.Circle(body, radius)
        shape.friction = 0.0
        shape.elasticity = 0.0
        self._space_add(body, shape)
        person = Person(name=name, body=body, shape=shape, radius=radius, speed=speed,
                        goals=[np.asarray(g, float) for g in goals], standing=standing,
                        color=tuple(int(c) for c in color), height=height)
        self.people.append(person)
        self._circles_static = None
        return person

    def remove_person(self, name: str) -> None:
        person = self.person(name)
        self._space_remove(person.body, person.shape)
        self.people.remove(person)
        self._circles_static = None

    def person(self, name: str) -> Person:
        for p in self.people:
            if p.name == name:
                return p
        raise KeyError(f"no person named {name!r}")

    def _make_map_points(self, entries: list[dict]) -> np.ndarray:
        # only walls carry map points (names are unique, see repro.world.spec)
        rows = {r["name"]: r for r in self._static_rows if r["physical"] and r["kind"] == "wall"}
        pts = []
        for m in entries:
            if "points" in m:
                pts.extend(m["points"])
                continue
            w = rows[m["wall"]]
            a, b = np.array(w["a"]), np.array(w["b"])
            s = self.rng.uniform(0.02, 0.98, m["count"])
            z = self.rng.uniform(m["z"][0], min(m["z"][1], w["height"]), m["count"])
            xy = a + s[:, None] * (b - a)
            pts.extend(np.column_stack([xy, z]).tolist())
        return np.array(pts, float).reshape(-1, 3)

    # ----------------------------------------------------------------- state
    def set_door(self, name: str, is_open: bool) -> None:
        """Open or close a door: a closed door is an obstacle for bodies and sensors."""
        door = next((d for d in self.doors if d.name == name), None)
        if door is None:
            raise KeyError(f"no door named {name!r}; doors: {[d.name for d in self.doors]}")
        if not isinstance(is_open, bool | np.bool_):
            raise ValueError(f"set_door: is_open: expected True or False, got {is_open!r}")
        is_open = bool(is_open)
        if door.is_open == is_open:
            return
        if is_open:
            self._space_remove(door.shape)
        else:
            self._space_add(door.shape)
        door.is_open = is_open
        self._segments_cache = None

    def step(self, n: int = 1) -> None:
        """Advance the world ``n`` fixed steps: crowd steering, then one pymunk step each."""
        for _ in range(n):
            if self.people:
                discs = None
                if self.crowd_avoids:
                    discs = (np.array([b.position for b, _ in self.crowd_avoids], float),
                             np.array([r for _, r in self.crowd_avoids], float))
                vel = crowd_velocities(self.people, self.segments(), self.rng, self.dt,
                                       discs=discs, positions=self.people_xy())
                # the property's setter itself (pymunk's __setattr__ hook costs more than it)
                for p, v in zip(self.people, vel.tolist(), strict=True):
                    _SET_VELOCITY(p.body, v)
            self.space.step(self.dt)
            self.steps += 1
            self.time = self.steps * self.dt

    # ----------------------------------------------------------------- geometry for sensors
    def segments(self) -> SegmentSet:
        """All vertical flat surfaces: walls, posters, door frames, closed doors, box faces."""
        if self._segments_cache is not None:
            return self._segments_cache
        rows = list(self._static_rows)
        for d in self.doors:
            if not d.is_open:
                rows.append({"a": list(d.a), "b": list(d.b), "color": list(d.color),
                             "height": d.height, "bottom": 0.0, "texture": "plain",
                             "kind": "door", "name": d.name})
        for o in self.objects.values():
            if o["shape"] != "box":
                continue
            c = _box_corners(o["center"], o["size"], o["angle"])
            for i in range(4):
                rows.append({"a": list(c[i]), "b": list(c[(i + 1) % 4]), "color": o["color"],
                             "height": o["height"], "bottom": o["bottom"],
                             "texture": o["texture"], "kind": o["kind"],
                             "name": f"{o['name']}.{i}"})
        self._segments_cache = SegmentSet(
            a=np.array([r["a"] for r in rows], float).reshape(-1, 2),
            b=np.array([r["b"] for r in rows], float).reshape(-1, 2),
            color=np.array([r["color"] for r in rows], np.uint8).reshape(-1, 3),
            height=np.array([r["height"] for r in rows], float),
            bottom=np.array([r["bottom"] for r in rows], float),
            texture=[r["texture"] for r in rows],
            kind=[r["kind"] for r in rows],
            name=[r["name"] for r in rows],
        )
        return self._segments_cache

    def circles(self) -> CircleSet:
        """Vertical cylinders: round objects and pillars (static) and people (current pose).

        Everything but the people's positions is kept between calls (the sensors ask every
        cycle) and rebuilt when an object or a person is added, moved or removed."""
        if self._circles_static is None:
            self._circles_static = self._circle_parts()
        centres, radius, color, height, bottom, kind, name = self._circles_static
        return CircleSet(
            center=np.concatenate([np.array(centres, float).reshape(-1, 2),
                                   self.people_xy()]),
            radius=radius.copy(), color=color.copy(), height=height.copy(),
            bottom=bottom.copy(), kind=list(kind), name=list(name),
        )

    def people_xy(self) -> np.ndarray:
        """(n, 2) positions of ``people``, in order: the doubles ``body.position`` holds.

        Read for every body of the space in one ``pymunk.batch`` call (one ``body.position``
        per person costs about 1.5 us, 40 times per step in a station crowd). The rows of the
        people among the space's bodies are kept while the space holds the same bodies in the
        same order (checked on every call by their ids); before the space is built (queued
        additions), or for a person whose body is not in it, each position is read alone.
        """
        n = len(self.people)
        if n == 0:
            return np.zeros((0, 2))
        if self._pending is None:
            buf = self._batch
            buf.clear()
            pymunk.batch.get_space_bodies(self._space, _BATCH_FIELDS, buf)
            ids = np.frombuffer(buf.int_buf(), dtype=np.uintp)
            rows = self._batch_rows
            if rows is None or not np.array_equal(rows[0], ids):
                where = {int(i): k for k, i in enumerate(ids)}
                rows = (ids.copy(), np.array([where.get(p.body.id, -1) for p in self.people],
                                             dtype=np.intp))
                self._batch_rows = rows
            if rows[1].min() >= 0:
                return np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, 2)[rows[1]]
        return np.array([tuple(p.body.position) for p in self.people], float).reshape(n, 2)

    def _circle_parts(self) -> tuple:
        rows = [(o["center"], o["radius"], o["color"], o["height"], o["bottom"], o["kind"],
                 o["name"]) for o in self.objects.values() if o["shape"] == "circle"]
        rows += [(None, p.radius, p.color, p.height, 0.0, "person", p.name)
                 for p in self.people]
        return ([r[0] for r in rows if r[0] is not None],
                np.array([r[1] for r in rows], float),
                np.array([r[2] for r in rows], np.uint8).reshape(-1, 3),
                np.array([r[3] for r in rows], float),
                np.array([r[4] for r in rows], float),
                [r[5] for r in rows], [r[6] for r in rows])

    def people_positions(self) -> dict[str, np.ndarray]:
        """Ground truth: name -> (x, y) of every person now (rows of :meth:`people_xy`)."""
        xy = self.people_xy()
        return {p.name: xy[i] for i, p in enumerate(self.people)}

    def bounds(self) -> tuple[float, float, float, float]:
        seg = self.segments()
        pts = np.vstack([seg.a, seg.b]) if len(seg) else np.zeros((1, 2))
        return float(pts[:, 0].min()), float(pts[:, 1].min()), float(pts[:, 0].max()), float(
            pts[:, 1].max())


def build_world(spec: dict, seed: int | None = None, source: str = "<spec>") -> World:
    """Validate ``spec`` (raw or already validated) and build the :class:`World`."""
    return World(validate_spec(spec, source), seed=seed)


def load_world(path: str | Path, seed: int | None = None) -> World:
    """Load a world spec file (``data/worlds/*.json``), validate it and build the world."""
    return World(load_spec(path), seed=seed)
