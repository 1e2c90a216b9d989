"""Robots: a pose and motion commands executed with noise.

Three noise models serve the papers:

- :class:`DiscreteOutcomeModel`: a command ends in one of a few discrete outcomes with fixed
  probabilities, as in Table 1 of Martín et al. (e.g. a turn ends after 0, 1, 2 or 3 quarter
  turns with p = 0.15, 0.70, 0.15, 0.0).
- :class:`OdometryNoise`: continuous Gaussian noise on distance and heading, proportional to
  the commanded motion, plus a systematic slip (rad of heading drift per metre walked), the
  humanoid paper's right-biased foot slippage.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from repro.geometry import wrap_angle


class DiscreteOutcomeModel:
    """Categorical outcome of a discrete action (Martín et al., Table 1).

    Parameters
    ----------
    probs : mapping outcome -> probability; outcomes are whole numbers (e.g. how many
        states or quarter turns the action really advanced). Probabilities must be >= 0 and
        sum to 1 within 1e-9.
    """

    def __init__(self, probs: Mapping[int, float]):
        if not probs:
            raise ValueError("DiscreteOutcomeModel needs at least one outcome")
        outcomes = np.array(sorted(probs), int)
        p = np.array([float(probs[k]) for k in outcomes])
        if np.any(~np.isfinite(p)) or np.any(p < 0):
            raise ValueError(f"outcome probabilities must be finite and >= 0, got {dict(probs)}")
        if abs(p.sum() - 1.0) > 1e-9:
            raise ValueError(f"outcome probabilities must sum to 1, got {p.sum():.6g}")
        self.outcomes = outcomes
        self.probs = p

    def sample(self, rng: np.random.Generator) -> int:
        return int(rng.choice(self.outcomes, p=self.probs))

    def as_dict(self) -> dict[int, float]:
        return {int(k): float(v) for k, v in zip(self.outcomes, self.probs, strict=True)}


@dataclass(frozen=True)
class OdometryNoise:
    """Continuous motion noise.

    sigma_d : std of the distance error per metre commanded.
    sigma_theta : std of the heading error (rad) per radian turned plus per metre walked.
    slip : systematic heading drift in rad per metre walked (negative drifts to the right).
    """

    sigma_d: float = 0.0
    sigma_theta: float = 0.0
    slip: float = 0.0

    def __post_init__(self):
        for name in ("sigma_d", "sigma_theta"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise ValueError(f"OdometryNoise.{name} must be finite and >= 0, got {v!r}")
        if not np.isfinite(self.slip):
            raise ValueError(f"OdometryNoise.slip must be finite, got {self.slip!r}")


@dataclass
class Robot:
    """A planar robot pose (x, y, theta) moved by noisy commands."""

    pose: np.ndarray
    noise: OdometryNoise = field(default_factory=OdometryNoise)

    def __post_init__(self):
        self.pose = np.asarray(self.pose, float).copy()
        if self.pose.shape != (3,) or not np.all(np.isfinite(self.pose)):
            raise ValueError(f"pose must be three finite numbers (x, y, theta), got {self.pose}")

    def move(self, distance: float, dtheta: float, rng: np.random.Generator | None = None,
             ) -> np.ndarray:
        """Turn by ``dtheta`` then walk ``distance`` along the new heading, with noise.

        The executed motion is ``d' = d (1 + sigma_d n1)``, ``dtheta' = dtheta + sigma_theta
        (|dtheta| + |d|) n2 + slip d``, where ``n1, n2 ~ N(0, 1)`` come from ``rng``;
        with ``rng=None`` only the systematic slip acts.
        """
        n1, n2 = (rng.standard_normal(2) if rng is not None else (0.0, 0.0))
        d = distance * (1.0 + self.noise.sigma_d * n1)
        th = dtheta + self.noise.sigma_theta * (abs(dtheta) + abs(distance)) * n2
        th += self.noise.slip * abs(distance)
        x, y, theta = self.pose
        # half the slip acts before the step, half after: a drift spread over the walk
        heading = theta + th - 0.5 * self.noise.slip * abs(distance)
        self.pose = np.array([x + d * np.cos(heading), y + d * np.sin(heading),
                              float(wrap_angle(theta + th))])
        return self.pose.copy()
