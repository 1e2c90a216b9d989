"""Sensor benchmarks: a 361-beam laser scan and a 64x48 camera render in the corridor."""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, timed_row
from repro.reference import ROOT
from repro.sensors import Camera, Laser, cast_rays_pymunk
from repro.sensors.camera_reference import render_reference
from repro.world import load_world


def rows(quick: bool = False):
    """Each fast sensor call against its baseline (same scene, alternating rounds)."""
    rounds = 3 if quick else 7
    world = load_world(ROOT / "data" / "worlds" / "corridor.json", seed=0)
    pose = np.array([1.0, 1.0, 0.1])
    laser = Laser(fov_deg=180, n_beams=361, max_range=8.0, sigma=0.0)
    ang = laser.angles + pose[2]
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    yield timed_row("laser scan, 361 beams (vectorised)", lambda: laser.scan(world, pose),
                    "per-ray Space.segment_query_first loop",
                    lambda: cast_rays_pymunk(world, pose[:2], dirs, laser.max_range),
                    rounds=rounds)
    cam = Camera(64, 48, fov_deg=90)
    cam_dirs = np.column_stack([np.cos(pose[2] + cam.column_angles()),
                                np.sin(pose[2] + cam.column_angles())])
    render = lambda: cam.render(world, pose, eye_height=0.3)  # noqa: E731
    yield timed_row("camera render 64x48 (one ray per column + z-buffer)", render,
                    "per-column segment_query_first rays only (no image)",
                    lambda: cast_rays_pymunk(world, pose[:2], cam_dirs, 50.0), rounds=rounds)
    yield timed_row("camera render 64x48 (one ray per column + z-buffer)", render,
                    "literal per-pixel renderer (same image)",
                    lambda: render_reference(cam, world, pose, eye_height=0.3), rounds=rounds,
                    baseline_rounds=2, baseline_min_time=0.0)
    pano = Camera(256, 64, panoramic=True)
    yield timed_row("panoramic render 256x64", lambda: pano.render(world, pose, eye_height=0.3),
                    rounds=rounds)


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))
