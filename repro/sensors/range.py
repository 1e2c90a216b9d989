"""Range sensors by ray casting: a laser range finder and short infrared beams."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.checks import as_array, as_bool, as_int, as_pose, as_real, as_rng
from repro.sensors.raycast import cast_beams

#: beams per laser at most (a SICK LMS has 361; the check keeps a typo from filling memory)
MAX_BEAMS = 100_000


def _check_pose(pose) -> np.ndarray:
    return as_pose("pose", pose)


@dataclass(frozen=True)
class Laser:
    """A planar laser range finder (e.g. SICK LMS: 361 beams over 180 deg, 0.5 deg apart).

    Parameters
    ----------
    fov_deg : field of view in (0, 360], centred on the heading.
    n_beams : number of beams (an int in [1, 100000]), spread evenly over the field of view:
        both ends included, except for a full circle (360 deg), whose last beam would repeat
        the first; there the beams are ``360 / n_beams`` deg apart starting behind the robot.
    max_range : beams with no return read ``max_range`` (positive, finite).
    sigma : std (m) of additive Gaussian range noise (finite, >= 0).
    height : mounting height (m, finite, >= 0); surfaces not spanning it are not seen.
    """

    fov_deg: float = 180.0
    n_beams: int = 361
    max_range: float = 8.0
    sigma: float = 0.01
    height: float = 0.4

    def __post_init__(self):
        as_real("Laser.fov_deg", self.fov_deg, lo=0, hi=360, lo_open=True)
        as_int("Laser.n_beams", self.n_beams, lo=1, hi=MAX_BEAMS)
        as_real("Laser.max_range", self.max_range, lo=0, lo_open=True)
        as_real("Laser.sigma", self.sigma, lo=0)
        as_real("Laser.height", self.height, lo=0)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles relative to the heading, from right (-fov/2) to left (+fov/2)."""
        half = np.radians(self.fov_deg) / 2
        if self.n_beams == 1:
            return np.zeros(1)
        if self.fov_deg == 360:  # a full circle: -pi is +pi, do not cast that beam twice
            return np.linspace(-half, half, int(self.n_beams), endpoint=False)
        return np.linspace(-half, half, int(self.n_beams))

    def scan(self, world, pose, rng: np.random.Generator | None = None, *,
             return_hits: bool = False):
        """Return ``(ranges, angles)``, or ``(ranges, angles, hit)`` with ``return_hits``.

        Noise is added only when ``rng`` is given (one normal draw per beam, also when
        ``sigma`` is 0, so a run's random stream does not depend on the noise level); returns
        stay clipped to [0, max_range] and beams without a return read ``max_range``. ``hit``
        indexes the surface each beam hit, as in :func:`repro.sensors.raycast.cast_rays`
        (segments first, then circles; -1 for none). A laser on or inside a surface reads 0.
        """
        pose = _check_pose(pose)
        as_rng("rng", rng, optional=True)
        return_hits = as_bool("return_hits", return_hits)
        ang = self.angles
        dirs = np.column_stack([np.cos(pose[2] + ang), np.sin(pose[2] + ang)])
        dist, hit = cast_beams(world, pose[:2], dirs, float(self.max_range), float(self.height))
        if rng is not None:
            valid = dist < self.max_range
            dist = np.where(valid, dist + rng.normal(0.0, self.sigma, dist.shape), dist)
            dist = np.clip(dist, 0.0, self.max_range)
        return (dist, ang, hit) if return_hits else (dist, ang)

    def points(self, ranges, angles, pose) -> np.ndarray:
        """World-frame end points (n, 2) of the beams that returned (max-range beams dropped).

        ``ranges`` (in [0, max_range]) and ``angles`` (rad, relative to the heading) are 1-D
        of one length, as returned by :meth:`scan`.
        """
        pose = _check_pose(pose)
        ranges = as_array("ranges", ranges, shape=(None,), nonneg=True)
        angles = as_array("angles", angles, shape=(None,))
        if ranges.shape != angles.shape:
            raise ValueError(f"ranges and angles must have the same length, got "
                             f"{ranges.shape[0]} and {angles.shape[0]}")
        if np.any(ranges > self.max_range):
            raise ValueError(f"ranges must be <= max_range ({self.max_range}), got "
                             f"{float(ranges.max())!r}")
        keep = ranges < self.max_range
        a = pose[2] + angles[keep]
        return pose[:2] + ranges[keep, None] * np.column_stack([np.cos(a), np.sin(a)])


@dataclass(frozen=True)
class Infrared:
    """A few short infrared range beams (e.g. at -45, 0, +45 deg), used to keep clear of walls.

    Parameters
    ----------
    angles_deg : one or more finite beam directions (deg) relative to the heading.
    max_range : beams with no return read ``max_range`` (positive, finite).
    sigma : std (m) of additive Gaussian range noise (finite, >= 0).
    height : mounting height (m, finite, >= 0).
    """

    angles_deg: tuple[float, ...] = (-45.0, 0.0, 45.0)
    max_range: float = 0.8
    sigma: float = 0.005
    height: float = 0.15

    def __post_init__(self):
        ang = as_array("Infrared.angles_deg", self.angles_deg, shape=(None,))
        if ang.size == 0 or ang.size > MAX_BEAMS:
            raise ValueError(f"Infrared.angles_deg must hold 1 to {MAX_BEAMS} angles, "
                             f"got {ang.size}")
        as_real("Infrared.max_range", self.max_range, lo=0, lo_open=True)
        as_real("Infrared.sigma", self.sigma, lo=0)
        as_real("Infrared.height", self.height, lo=0)

    def read(self, world, pose, rng: np.random.Generator | None = None) -> np.ndarray:
        """Ranges (m) of the beams, clipped to [0, max_range]; noisy when ``rng`` is given."""
        pose = _check_pose(pose)
        as_rng("rng", rng, optional=True)
        ang = pose[2] + np.radians(np.asarray(self.angles_deg, float))
        dirs = np.column_stack([np.cos(ang), np.sin(ang)])
        dist, _ = cast_beams(world, pose[:2], dirs, float(self.max_range), float(self.height))
        if rng is not None and self.sigma > 0:
            dist = np.clip(dist + rng.normal(0.0, self.sigma, dist.shape), 0.0, self.max_range)
        return dist
