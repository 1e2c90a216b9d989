"""The small humanoid's camera: the NAO top camera (the paper's robot, sec. 7).

The paper gives no intrinsics. We use the manufacturer's figures for the NAO H25 v4 head
(Aldebaran documentation, "Video camera"): sensor MT9M114, field of view 72.6 deg diagonal,
60.9 deg horizontal, 47.6 deg vertical, streamed at 640 x 480 (the resolution PTAM works at).
The eye height is that of the top camera: foot 45.19 + tibia 102.9 + thigh 100 + hip offset
85 + neck offset 126.5 + camera offset 63.64 mm = 0.523 m with straight legs (Aldebaran
"Links" tables); NAO walks with bent knees, so we take 0.50 m. The head is locked and the top
camera's 1.2 deg downward tilt is neglected: the optical axis is horizontal, as in
:func:`repro.sensors.projection.camera_extrinsics`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.sensors.camera import camera_matrix


@dataclass(frozen=True)
class HumanoidCamera:
    """A pinhole camera mounted on the robot with a horizontal optical axis.

    Attributes
    ----------
    width, height : image size in pixels.
    hfov_deg : horizontal field of view (deg).
    eye_height : height of the optical centre above the floor (m).
    """

    width: int = 640
    height: int = 480
    hfov_deg: float = 60.9
    eye_height: float = 0.50

    def __post_init__(self):
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"image size must be positive, got {self.width} x {self.height}")
        if not 0 < self.hfov_deg < 180:
            raise ValueError(f"hfov_deg must be in (0, 180), got {self.hfov_deg!r}")
        if not self.eye_height > 0:
            raise ValueError(f"eye_height must be > 0 m, got {self.eye_height!r}")

    @property
    def K(self) -> np.ndarray:
        """OpenCV intrinsic matrix (square pixels, principal point at the image centre)."""
        return camera_matrix(self.width, self.height, self.hfov_deg)

    @property
    def image_size(self) -> tuple[int, int]:
        return (self.width, self.height)

    @property
    def vfov_deg(self) -> float:
        """Vertical field of view implied by K (47.6 deg for the NAO figures)."""
        f = self.K[0, 0]
        return float(np.degrees(2 * np.arctan(self.height / 2 / f)))


NAO = HumanoidCamera()
