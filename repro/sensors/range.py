"""Range sensors by ray casting: a laser range finder and short infrared beams."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.sensors.raycast import cast_rays


def _check_pose(pose) -> np.ndarray:
    pose = np.asarray(pose, float)
    if pose.shape != (3,) or not np.all(np.isfinite(pose)):
        raise ValueError(f"pose must be three finite numbers (x, y, theta), got {pose!r}")
    return pose


@dataclass(frozen=True)
class Laser:
    """A planar laser range finder (e.g. SICK LMS: 361 beams over 180 deg, 0.5 deg apart).

    Parameters
    ----------
    fov_deg : field of view, centred on the heading.
    n_beams : number of beams, spread evenly over the field of view (ends included).
    max_range : beams with no return read ``max_range``.
    sigma : std (m) of additive Gaussian range noise.
    height : mounting height (m); surfaces not spanning it are not seen.
    """

    fov_deg: float = 180.0
    n_beams: int = 361
    max_range: float = 8.0
    sigma: float = 0.01
    height: float = 0.4

    def __post_init__(self):
        if not 0 < self.fov_deg <= 360:
            raise ValueError(f"Laser.fov_deg must be in (0, 360], got {self.fov_deg!r}")
        if int(self.n_beams) != self.n_beams or self.n_beams < 1:
            raise ValueError(f"Laser.n_beams must be a whole number >= 1, got {self.n_beams!r}")
        if not np.isfinite(self.max_range) or self.max_range <= 0:
            raise ValueError(f"Laser.max_range must be > 0, got {self.max_range!r}")
        if not np.isfinite(self.sigma) or self.sigma < 0:
            raise ValueError(f"Laser.sigma must be >= 0, got {self.sigma!r}")

    @property
    def angles(self) -> np.ndarray:
        """Beam angles relative to the heading, from right (-fov/2) to left (+fov/2)."""
        half = np.radians(self.fov_deg) / 2
        if self.n_beams == 1:
            return np.zeros(1)
        return np.linspace(-half, half, int(self.n_beams))

    def scan(self, world, pose, rng: np.random.Generator | None = None, *,
             return_hits: bool = False):
        """Return ``(ranges, angles)``, or ``(ranges, angles, hit)`` with ``return_hits``.

        Noise is added only when ``rng`` is given (one normal draw per beam, also when
        ``sigma`` is 0, so a run's random stream does not depend on the noise level); returns
        stay clipped to [0, max_range] and beams without a return read ``max_range``. ``hit``
        indexes the surface each beam hit, as in :func:`repro.sensors.raycast.cast_rays`
        (segments first, then circles; -1 for none).
        """
        pose = _check_pose(pose)
        ang = self.angles
        dirs = np.column_stack([np.cos(pose[2] + ang), np.sin(pose[2] + ang)])
        dist, hit = cast_rays(world, pose[:2], dirs, self.max_range, z=self.height)
        if rng is not None:
            valid = dist < self.max_range
            dist = np.where(valid, dist + rng.normal(0.0, self.sigma, dist.shape), dist)
            dist = np.clip(dist, 0.0, self.max_range)
        return (dist, ang, hit) if return_hits else (dist, ang)

    def points(self, ranges, angles, pose) -> np.ndarray:
        """World-frame end points (n, 2) of the beams that returned (max-range beams dropped)."""
        pose = _check_pose(pose)
        ranges, angles = np.asarray(ranges, float), np.asarray(angles, float)
        keep = ranges < self.max_range
        a = pose[2] + angles[keep]
        return pose[:2] + ranges[keep, None] * np.column_stack([np.cos(a), np.sin(a)])


@dataclass(frozen=True)
class Infrared:
    """A few short infrared range beams (e.g. at -45, 0, +45 deg), used to keep clear of walls."""

    angles_deg: tuple[float, ...] = (-45.0, 0.0, 45.0)
    max_range: float = 0.8
    sigma: float = 0.005
    height: float = 0.15

    def read(self, world, pose, rng: np.random.Generator | None = None) -> np.ndarray:
        pose = _check_pose(pose)
        ang = pose[2] + np.radians(np.asarray(self.angles_deg, float))
        dirs = np.column_stack([np.cos(ang), np.sin(ang)])
        dist, _ = cast_rays(world, pose[:2], dirs, self.max_range, z=self.height)
        if rng is not None and self.sigma > 0:
            dist = np.clip(dist + rng.normal(0.0, self.sigma, dist.shape), 0.0, self.max_range)
        return dist
