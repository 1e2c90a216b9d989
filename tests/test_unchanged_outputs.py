"""Argument checks must not change any result for valid inputs.

``tests/data/unchanged_outputs.npz`` holds the outputs of the sensors, the filters, the
association and ``wrap_angle`` on valid inputs (a laser scan, infrared, ray casts, pinhole and
panoramic renders and map-point projections in every ``data/worlds`` file; a Markov run, a
particle-filter run, flow and greedy assignments), computed by :func:`compute` on the code
before the argument checks were added (``python tests/test_unchanged_outputs.py --write``).
The test recomputes them: images, hit indices and matchings must be equal; floats equal to
1e-9 (the stored values are bit-identical on the machine that wrote them; the tolerance only
absorbs last-bit differences of numpy's CPU-specific sin/cos/exp kernels on other machines).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data" / "unchanged_outputs.npz"
WORLDS = ("corridor", "kluge_station", "martin_office", "porta_room", "room", "station")


def _poses(world, rng, n):
    seg = world.segments()
    pts = np.vstack([seg.a, seg.b])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    xy = rng.uniform(lo + 0.3, hi - 0.3, (n, 2))
    return np.column_stack([xy, rng.uniform(-np.pi, np.pi, n)])


def _sensors(out: dict) -> None:
    from repro.sensors import Camera, Infrared, Laser, cast_rays, project_points
    from repro.world import load_world

    for name in WORLDS:
        w = load_world(ROOT / "data" / "worlds" / f"{name}.json", seed=0)
        w.step(5)
        rng = np.random.default_rng(sum(map(ord, name)))
        poses = _poses(w, rng, 3)
        eye = min(0.5, 0.5 * w.ceiling_height)
        for i, pose in enumerate(poses):
            key = f"{name}/{i}"
            r, _, hit = Laser().scan(w, pose, return_hits=True)
            out[f"{key}/laser"], out[f"{key}/laser_hit"] = r, hit
            out[f"{key}/laser_noisy"] = Laser(fov_deg=270, n_beams=100, sigma=0.05).scan(
                w, pose, np.random.default_rng(i))[0]
            out[f"{key}/ir"] = Infrared().read(w, pose, np.random.default_rng(i))
            ang = rng.uniform(-np.pi, np.pi, 64)
            dirs = np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0.5, 2.0, (64, 1))
            d, h = cast_rays(w, pose[:2], dirs, 30.0, include_circles=bool(i % 2))
            out[f"{key}/rays"], out[f"{key}/rays_hit"] = d, h
            cam = Camera(64, 48, fov_deg=90)
            img, depth = cam.render(w, pose, eye_height=eye, pan=0.3, depth=True)
            out[f"{key}/render"], out[f"{key}/depth"] = img, depth
            out[f"{key}/pano"] = Camera(96, 24, panoramic=True, vfov_deg=70).render(
                w, pose, eye_height=eye)
            pts = np.vstack([w.map_points.reshape(-1, 3),
                             np.column_stack([w.lights, np.full(len(w.lights),
                                                                w.ceiling_height)])])
            if len(pts):
                uv, vis = project_points(w, pts, pose, cam.K, (64, 48), eye, pan=0.3)
                out[f"{key}/uv"], out[f"{key}/visible"] = uv, vis


def _estimators(out: dict) -> None:
    from repro.estimation.markov import (
        SensorModel,
        TopologicalMarkov,
        belief_mode,
        build_action_model,
        entropy,
        known_belief,
    )
    from repro.estimation.particle import AuxiliaryParticleFilter, uniform_poses
    from repro.geometry import wrap_angle
    from repro.tracking.association import flow_assign, gate_radius, greedy_assign

    rng = np.random.default_rng(9)
    n_nodes = 6
    nb = -np.ones((n_nodes, 4), dtype=int)
    for k in range(n_nodes - 1):
        nb[k, 1], nb[k + 1, 3] = k + 1, k
    T = build_action_model(nb)
    tabs = []
    for m in (3, 4):
        t = rng.random((m, 4 * n_nodes)) + 1e-3
        tabs.append(t / t.sum(axis=0))
    f = TopologicalMarkov(T, SensorModel(tabs))
    acts = [None] + [str(a) for a in rng.choice(["F", "TL", "TR"], 19)]
    obs = [(int(rng.integers(3)), int(rng.integers(4))) for _ in range(20)]
    bels = f.run(known_belief(4 * n_nodes, 5), acts, obs)
    out["markov/beliefs"] = bels
    out["markov/entropy"] = np.array([entropy(b) for b in bels]
                                     + [entropy(b, normalised=False) for b in bels])
    out["markov/mode"] = np.array([belief_mode(b) for b in bels])

    per = np.array([False, False, True])
    low, high = np.array([0.0, 0.0, -np.pi]), np.array([4.0, 2.0, np.pi])
    prng = np.random.default_rng(3)
    pf = AuxiliaryParticleFilter(uniform_poses(200, low, high, prng, per), prng, periodic=per,
                                 bounds=(low, high), collapse_floor=1e-12)
    for k in range(6):
        c = np.array([2.0 + 0.1 * k, 1.0, 0.3])
        pf.step(lambda x, c=c: np.exp(-((x[:, 0] - c[0]) ** 2 + (x[:, 1] - c[1]) ** 2) / 0.2
                                      - (1 - np.cos(x[:, 2] - c[2]))),
                delta=[0.1, 0.0, 0.2], noise_sigma=[0.05, 0.05, 0.02] if k % 2 else None)
    out["particle/particles"], out["particle/weights"] = pf.particles, pf.weights
    out["particle/mean"] = pf.mean()
    out["particle/spread"] = np.array([pf.spread()])

    old = rng.uniform(0, 10, (40, 2))
    new = np.vstack([old[:35] + rng.normal(0, 0.2, (35, 2)), rng.uniform(0, 10, (4, 2))])
    gate = gate_radius(0.1, 2.0, 0.3)
    for name, (r, c) in (("flow", flow_assign(old, new, gate)),
                         ("components", flow_assign(old, new, gate, method="components")),
                         ("greedy", greedy_assign(old, new, gate)),
                         ("greedy_global", greedy_assign(old, new, gate, order="global"))):
        out[f"assoc/{name}"] = np.concatenate([r, c])
    out["geometry/wrap"] = wrap_angle(rng.uniform(-50, 50, 500))


def compute() -> dict:
    out: dict = {}
    _sensors(out)
    _estimators(out)
    return out


@pytest.fixture(scope="module")
def stored():
    with np.load(DATA) as z:
        return dict(z)


@pytest.fixture(scope="module")
def now():
    return compute()


def test_same_keys(stored, now):
    assert sorted(stored) == sorted(now)


@pytest.mark.parametrize("group", ["sensors", "estimators"])
def test_outputs_unchanged_for_valid_inputs(stored, now, group):
    est = ("markov/", "particle/", "assoc/", "geometry/")
    keys = [k for k in stored if k.startswith(est) == (group == "estimators")]
    assert keys
    for k in keys:
        a, b = stored[k], now[k]
        assert a.shape == b.shape and a.dtype == b.dtype, k
        if a.dtype.kind == "f":
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-9, equal_nan=True, err_msg=k)
        else:
            assert np.array_equal(a, b), k


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        raise SystemExit("usage: python tests/test_unchanged_outputs.py --write")
    DATA.parent.mkdir(exist_ok=True)
    np.savez_compressed(DATA, **compute())
    print(f"wrote {DATA}")
