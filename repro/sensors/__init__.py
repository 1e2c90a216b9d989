"""Sensors by ray casting: laser, infrared, rendering camera, pinhole projection."""

from repro.sensors.camera import Camera, camera_matrix, to_grey
from repro.sensors.projection import camera_extrinsics, project_points
from repro.sensors.range import Infrared, Laser
from repro.sensors.raycast import Hits, cast_rays, cast_rays_pymunk, intersect_all

__all__ = [
    "Camera", "Hits", "Infrared", "Laser", "camera_extrinsics", "camera_matrix", "cast_rays",
    "cast_rays_pymunk", "intersect_all", "project_points", "to_grey",
]
