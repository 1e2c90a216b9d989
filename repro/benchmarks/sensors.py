"""Sensor benchmarks: a 361-beam laser scan and a 64x48 camera render in the corridor."""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, per_call
from repro.reference import ROOT
from repro.sensors import Camera, Laser, cast_rays_pymunk
from repro.sensors.camera_reference import render_reference
from repro.world import load_world


def run() -> list[BenchRow]:
    world = load_world(ROOT / "data" / "worlds" / "corridor.json", seed=0)
    pose = np.array([1.0, 1.0, 0.1])
    laser = Laser(fov_deg=180, n_beams=361, max_range=8.0, sigma=0.0)
    ang = laser.angles + pose[2]
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    t_scan = per_call(lambda: laser.scan(world, pose))
    t_loop = per_call(lambda: cast_rays_pymunk(world, pose[:2], dirs, laser.max_range),
                      repeats=3)
    cam = Camera(64, 48, fov_deg=90)
    t_render = per_call(lambda: cam.render(world, pose, eye_height=0.3))
    cam_dirs = np.column_stack([np.cos(pose[2] + cam.column_angles()),
                                np.sin(pose[2] + cam.column_angles())])
    t_cols = per_call(lambda: cast_rays_pymunk(world, pose[:2], cam_dirs, 50.0), repeats=3)
    t_literal = per_call(lambda: render_reference(cam, world, pose, eye_height=0.3),
                         min_time=0.0, repeats=1)
    pano = Camera(256, 64, panoramic=True)
    t_pano = per_call(lambda: pano.render(world, pose, eye_height=0.3), repeats=3)
    return [
        BenchRow("laser scan, 361 beams (vectorised)", t_scan,
                 "per-ray Space.segment_query_first loop", t_loop),
        BenchRow("camera render 64x48 (one ray per column + z-buffer)", t_render,
                 "per-column segment_query_first rays only (no image)", t_cols),
        BenchRow("camera render 64x48 (one ray per column + z-buffer)", t_render,
                 "literal per-pixel renderer (same image)", t_literal),
        BenchRow("panoramic render 256x64", t_pano),
    ]
