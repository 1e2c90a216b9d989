"""Simulated 2-D pymunk worlds built from declarative specs."""

from repro.world.build import CircleSet, Door, SegmentSet, World, build_world, load_world
from repro.world.crowd import Person
from repro.world.robot import DiscreteOutcomeModel, OdometryNoise, Robot, wrap_angle
from repro.world.spec import WorldSpecError, load_spec, validate_spec

__all__ = [
    "CircleSet", "Door", "DiscreteOutcomeModel", "OdometryNoise", "Person", "Robot",
    "SegmentSet", "World", "WorldSpecError", "build_world", "load_spec", "load_world",
    "validate_spec", "wrap_angle",
]
