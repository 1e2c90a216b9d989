"""OpenCV detectors of Martín et al. (sec 3.2): ceiling lights, doors, side landmarks.

All three work on rendered RGB pixels only (no depth, no geometry):

* :func:`detect_ceiling_lights` -- "Depth": bright blobs above the horizon (Fig. 5, green
  boxes); their number falls as the robot nears the end of the corridor.
* :func:`detect_doors` -- "Doors": a colour filter for the door colour, keeping regions that
  stand on the floor side of the horizon and are taller than wide (at least ``min_aspect``
  times: door leaves and vertical jambs), or cut off by the top of the image (a door seen
  face-on from close by) (Fig. 6, blue boxes).
* :func:`classify_side` -- "Nearby landmarks": what is on one side of the robot, from an image
  taken with the head turned to about +-90 deg: a door, a wall, or an opening (no surface
  nearby, e.g. a corridor crossing or an open door with a room behind it).

Thresholds are in pixels of the image passed in and were set by looking at renders of the
office world (stated in the notebook); they are not fitted to any paper number.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

WALL, DOOR, OPEN = 0, 1, 2
LANDMARK_NAMES = ("wall", "door", "open")

#: HSV window of the door colour (150, 75, 30) under the renderer's shading (OpenCV H 0..180)
DOOR_HSV_LO = np.array([5, 140, 25], np.uint8)
DOOR_HSV_HI = np.array([20, 255, 255], np.uint8)


@dataclass(frozen=True)
class Detection:
    """Boxes ``(x, y, w, h)`` in pixels, and how many."""

    boxes: np.ndarray

    @property
    def count(self) -> int:
        return len(self.boxes)


def _check_image(img) -> np.ndarray:
    img = np.asarray(img)
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8 or img.size == 0:
        raise ValueError(f"expected a non-empty (H, W, 3) uint8 RGB image, got "
                         f"{img.dtype} {img.shape}")
    return img


def _components(mask: np.ndarray, min_area: int):
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    keep = stats[1:, cv2.CC_STAT_AREA] >= min_area
    return stats[1:][keep]


def detect_ceiling_lights(img, *, min_value: int = 235, min_area: int = 1) -> Detection:
    """Count ceiling lights: connected bright (near-white) blobs in the upper half.

    Parameters
    ----------
    img : (H, W, 3) uint8 RGB image looking ahead.
    min_value : every channel must be at least this bright (lights render at ~(255, 255, 235);
        the shaded ceiling stays below ~205).
    min_area : smallest blob in pixels.
    """
    img = _check_image(img)
    h = img.shape[0]
    mask = np.all(img >= min_value, axis=2)
    mask[(h + 1) // 2:] = False  # the ceiling is above the horizon
    st = _components(mask, min_area)
    boxes = st[:, :4] if len(st) else np.zeros((0, 4), int)
    return Detection(np.asarray(boxes, int).reshape(-1, 4))


def door_mask(img) -> np.ndarray:
    """Pixels of the door colour (HSV window), as a bool mask."""
    img = _check_image(img)
    hsv = cv2.cvtColor(img, cv2.COLOR_RGB2HSV)
    return cv2.inRange(hsv, DOOR_HSV_LO, DOOR_HSV_HI) > 0


def detect_doors(img, *, min_height: int = 3, min_aspect: float = 1.2,
                 face_aspect: float = 0.4, min_area: int = 3) -> Detection:
    """Count doors ahead: door-coloured regions that look like doors (tall, on the floor).

    Sec 3.2: "the doors are supposed to be perpendicular to the floor and the jambs parallel
    to them". A region of at least ``min_area`` pixels whose bounding box is at least
    ``min_height`` pixels tall and reaches below the horizon (doors stand on the floor) is
    kept if

    * it is at least ``min_aspect`` times as tall as it is wide: a door leaf (about twice as
      tall as wide, narrower still seen at an angle down the corridor) or a jamb; or
    * it touches the top row of the image and is at least ``face_aspect`` times as tall as
      wide: a door seen nearly face-on from close by, whose top the image cuts off, so that
      its visible part can be wider than tall.

    Wide, low regions that the image does not cut (a fragment of a door beside a person) are
    not counted. The two frame posts of an open door are separate regions and count as two
    doors; that is a genuine failure mode.
    """
    img = _check_image(img)
    h = img.shape[0]
    m = door_mask(img)
    st = _components(m, min_area)
    out = []
    horizon = (h - 1) / 2
    for x, y, w, hh, _area in st:
        if hh < min_height:
            continue
        if y + hh - 1 < horizon:  # entirely above the horizon: not standing on the floor
            continue
        upright = hh >= min_aspect * w
        face_on = y == 0 and hh >= face_aspect * w  # cut off by the top of the image
        if not (upright or face_on):
            continue
        out.append((x, y, w, hh))
    return Detection(np.asarray(out, int).reshape(-1, 4))


def side_features(img, *, band: float = 0.4, floor_value: int = 150,
                  floor_sat: int = 90) -> tuple[float, float]:
    """(door fraction, floor depth) of the central ``band`` of columns of a side image.

    door fraction : share of the band's pixels with the door colour.
    floor depth : median over the band's columns of how many rows below the horizon the floor
        reaches up to (the floor-surface boundary), as a fraction of the image height. A
        surface near the robot meets the floor far below the horizon; an opening (far
        surface) meets it near the horizon.
    """
    img = _check_image(img)
    h, w = img.shape[:2]
    c0 = int(round(w * (1 - band) / 2))
    c1 = max(c0 + 1, int(round(w * (1 + band) / 2)))
    sub = img[:, c0:c1]
    dm = door_mask(sub)
    hsv = cv2.cvtColor(sub, cv2.COLOR_RGB2HSV)
    floor = (hsv[..., 2] < floor_value) & (hsv[..., 1] < floor_sat) & ~dm
    cy = (h - 1) / 2
    start = int(np.ceil(cy))
    depths = []
    for j in range(sub.shape[1]):
        col = floor[start:, j]
        # boundary: first row below the horizon from which everything down is floor
        not_floor = np.nonzero(~col)[0]
        first_floor = 0 if len(not_floor) == 0 else not_floor[-1] + 1
        depths.append(first_floor + start - cy)
    return float(dm.mean()), float(np.median(depths)) / h


def classify_side(img, *, door_frac: float = 0.3, open_depth: float = 0.1) -> int:
    """Landmark on one side: DOOR, WALL or OPEN, from a side image (head at about +-90 deg).

    OPEN if the surface meets the floor less than ``open_depth`` x image height below the
    horizon (nothing within ~2 m); otherwise DOOR if more than ``door_frac`` of the central
    band has the door colour, else WALL.
    """
    frac, depth = side_features(img)
    if depth < open_depth:
        return OPEN
    if frac > door_frac:
        return DOOR
    return WALL


def draw_detections(img, lights: Detection | None = None, doors: Detection | None = None,
                    scale: int = 1) -> np.ndarray:
    """Copy of ``img`` (upscaled by ``scale``) with lights boxed green and doors blue."""
    img = _check_image(img)
    out = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    for det, color in ((lights, (0, 255, 0)), (doors, (0, 80, 255))):
        if det is None:
            continue
        for x, y, w, h in det.boxes:
            cv2.rectangle(out, (int(x * scale) - 1, int(y * scale) - 1),
                          (int((x + w) * scale), int((y + h) * scale)), color, 1)
    return out
