"""Walking simulation: CoM and footsteps from the WPG, foot slippage, the camera pose.

The walking pattern generator (:mod:`repro.humanoid.qp`) plans in the robot's own odometry
frame and knows nothing of slippage. The robot's true pose in the world is that plan composed
with an accumulated rigid transform ``slip`` (x, y, theta): every time a foot lands it slips,
turning the whole robot about the landing foot and shifting it sideways. So an open-loop walk
drifts (Fig. 1 of the paper) and only localization can see it.

Slippage (our model; the paper reports the drift but no distribution): at each landing,

    yaw slip   d_theta ~ N(mu_theta, sigma_theta),  mu_theta = -1.0 deg, sigma_theta = 1.5 deg
    side slip  d_side  ~ N(mu_side, sigma_side),    mu_side = -0.3 cm,   sigma_side = 0.5 cm

negative meaning to the right (clockwise; towards the robot's right), independent across
steps. The head is locked (sec. 3): the camera sits above the CoM at the NAO eye height with
the torso's yaw.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from repro.humanoid.qp import Plan, Support, WPGParams, plan, rot


@dataclass(frozen=True)
class Slippage:
    """Per-step slip distribution (see the module doc); angles in rad, lengths in m."""

    mu_theta: float = np.radians(-1.0)
    sigma_theta: float = np.radians(1.5)
    mu_side: float = -0.003
    sigma_side: float = 0.005

    def __post_init__(self):
        if self.sigma_theta < 0 or self.sigma_side < 0:
            raise ValueError("Slippage: standard deviations must be >= 0")

    def sample(self, rng: np.random.Generator) -> tuple[float, float]:
        return (float(rng.normal(self.mu_theta, self.sigma_theta)),
                float(rng.normal(self.mu_side, self.sigma_side)))


NO_SLIP = Slippage(0.0, 0.0, 0.0, 0.0)


def _wrap(a: float) -> float:
    """:func:`repro.geometry.wrap_angle` of one finite angle, without its input checks (the
    same floating-point operations, so the same result; the walk calls it thousands of
    times per run)."""
    w = (a + np.pi) % (2.0 * np.pi) - np.pi
    return w - 2.0 * np.pi if w >= np.pi else w


def compose(a, b) -> np.ndarray:
    """SE(2) composition ``a o b`` of poses (x, y, theta)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    xy = a[:2] + rot(a[2]) @ b[:2]
    return np.array([xy[0], xy[1], _wrap(a[2] + b[2])])


def inverse(a) -> np.ndarray:
    a = np.asarray(a, float)
    xy = -rot(a[2]).T @ a[:2]
    return np.array([xy[0], xy[1], -a[2]])


@dataclass
class Walker:
    """The simulated robot: WPG state in its odometry frame plus the true slip transform.

    Create with :meth:`start`. ``step`` advances one sample T of the WPG.
    """

    params: WPGParams
    com: np.ndarray  # (3, 2) CoM state in the odometry frame
    yaw: float  # torso yaw in the odometry frame
    support: Support
    other_foot: np.ndarray  # (3,) x, y, theta of the foot in the air / last landed
    slip: np.ndarray  # (3,) odometry frame -> world
    slippage: Slippage
    t: float = 0.0
    n_steps: int = 0
    last_plan: Plan | None = None
    log: dict = field(default_factory=lambda: {"t": [], "com": [], "zmp": [], "camera": []})
    footprints: list = field(default_factory=list)  # world (x, y, theta, side) of each landing

    @classmethod
    def start(cls, params: WPGParams, pose, slippage: Slippage = NO_SLIP) -> Walker:
        """Standing at world ``pose`` (x, y, heading of the camera base), feet side by side,
        in double support: the first support rectangle spans both feet."""
        half_w = 0.05
        pose = np.asarray(pose, float)
        left = np.array([0.0, half_w])
        support = Support(foot=left, theta=0.0, side=+1, remaining=params.step_samples,
                          centre=np.zeros(2),
                          half=np.array([params.foot_half[0], half_w + params.foot_half[1]]))
        w = cls(params=params, com=np.zeros((3, 2)), yaw=0.0, support=support,
                other_foot=np.array([0.0, -half_w, 0.0]), slip=pose.copy(), slippage=slippage)
        w.footprints += [(*w.world(left, 0.0), 1), (*w.world(np.array([0.0, -half_w]), 0.0), -1)]
        return w

    def world(self, xy, theta=0.0) -> np.ndarray:
        """An odometry-frame point/pose in world coordinates."""
        return compose(self.slip, [xy[0], xy[1], theta])

    @property
    def odometry_pose(self) -> np.ndarray:
        return np.array([self.com[0, 0], self.com[0, 1], self.yaw])

    @property
    def camera_pose(self) -> np.ndarray:
        """True camera base pose in the world (above the CoM, the torso's yaw)."""
        return self.world(self.com[0], self.yaw)

    def future_thetas(self, yaw_rate: float) -> np.ndarray:
        """Orientations of the future feet: the torso yaw extrapolated with ``yaw_rate`` to
        each landing, limited to ``max_turn`` per step (fixed inside the next QP)."""
        p = self.params
        n_max = 1 + (p.N - 1) // p.step_samples + 1
        out, prev = [], self.support.theta
        for s in range(n_max):
            t_land = (self.support.remaining + s * p.step_samples) * p.T
            target = self.yaw + yaw_rate * t_land
            d = float(np.clip(_wrap(target - prev), -p.max_turn, p.max_turn))
            prev = prev + d
            out.append(prev)
        return np.array(out)

    def step(self, v_ref, yaw_rate: float, rng: np.random.Generator | None) -> bool:
        """One WPG sample with the reference velocity ``v_ref`` (odometry frame, m/s) and the
        torso turning at ``yaw_rate`` (rad/s). Returns True when a foot landed."""
        p = self.params
        pl = plan(p, self.com, self.support, v_ref, self.future_thetas(yaw_rate))
        self.last_plan = pl
        self.com = p.model.A @ self.com + np.outer(p.model.B, pl.u[0])
        self.yaw = float(self.yaw + yaw_rate * p.T)
        self.t += p.T
        self.log["t"].append(self.t)
        self.log["com"].append(self.world(self.com[0])[:2])
        self.log["zmp"].append(self.world(p.model.c @ self.com)[:2])
        self.log["camera"].append(self.camera_pose)
        rem = self.support.remaining - 1
        if rem > 0:
            s = self.support
            self.support = Support(s.foot, s.theta, s.side, rem, s.centre, s.half)
            return False
        # the next foot lands where the last QP placed it, with the orientation it was given
        foot, th = pl.feet[0], float(pl.thetas[0])
        prev = self.support
        self.other_foot = np.array([prev.foot[0], prev.foot[1], prev.theta])
        side = -prev.side
        self.support = Support(foot=foot.copy(), theta=th, side=side, remaining=p.step_samples,
                               centre=foot.copy(), half=np.asarray(p.foot_half, float))
        self.n_steps += 1
        if rng is not None and self.slippage != NO_SLIP:
            d_th, d_side = self.slippage.sample(rng)
            w_foot = self.world(foot)
            # rotate the whole robot about the landing foot, then shift it sideways
            turn = compose([w_foot[0], w_foot[1], d_th], [-w_foot[0], -w_foot[1], 0.0])
            heading = float(self.slip[2] + th + d_th)
            shift = d_side * np.array([-np.sin(heading), np.cos(heading)])
            self.slip = compose([shift[0], shift[1], 0.0], compose(turn, self.slip))
        self.footprints.append((*self.world(foot, th), side))
        return True
