"""Detectors of Martín et al. on rendered images with a known number of lights and doors."""

import numpy as np
import pytest

from repro.sensors import Camera
from repro.sensors.detectors_martin import (
    DOOR,
    OPEN,
    WALL,
    classify_side,
    detect_ceiling_lights,
    detect_doors,
    draw_detections,
)
from repro.world import build_world

DOOR_COLOR = [150, 75, 30]


def corridor(lights, north_doors=(), south_doors=(), length=14.0, open_doors=()):
    """A 2 m wide corridor along +x with lights on the centre line and doors in the walls."""
    walls, doors = [], []

    def side(y, starts, tag):
        cur = 0.0
        for i, x in enumerate(sorted(starts)):
            walls.append({"a": [cur, y], "b": [x, y]})
            name = f"{tag}{i}"
            doors.append({"name": name, "a": [x, y], "b": [x + 1.0, y], "color": DOOR_COLOR,
                          "open": name in open_doors})
            cur = x + 1.0
        walls.append({"a": [cur, y], "b": [length, y]})

    side(2.0, north_doors, "n")
    side(0.0, south_doors, "s")
    walls += [{"a": [0, 0], "b": [0, 2]}, {"a": [length, 0], "b": [length, 2]}]
    # rooms behind the doors (so an open door shows a room, not the void)
    for x in north_doors:
        walls.append({"a": [x - 1, 5], "b": [x + 2, 5]})
    for x in south_doors:
        walls.append({"a": [x - 1, -3], "b": [x + 2, -3]})
    spec = {"name": "test", "ceiling_height": 2.5, "light_radius": 0.3, "walls": walls,
            "doors": doors, "lights": [[x, 1.0] for x in lights]}
    return build_world(spec, seed=0)


CAM = Camera(120, 90, 90.0)
SIDE = Camera(48, 36, 90.0)
POSE = (0.5, 1.0, 0.0)


@pytest.mark.parametrize("lights", [[], [4.0], [4.0, 7.0], [3.5, 5.0, 6.5, 8.0]])
def test_counts_known_number_of_lights(lights):
    img = CAM.render(corridor(lights), POSE, eye_height=0.3)
    assert detect_ceiling_lights(img).count == len(lights)


def test_far_lights_fall_below_one_pixel():
    """The count is a depth cue: lights > ~10 m away are thinner than a pixel row and vanish."""
    img = CAM.render(corridor([4.0, 13.5]), POSE, eye_height=0.3)
    assert detect_ceiling_lights(img).count == 1


@pytest.mark.parametrize("north,south", [((), ()), ((3.0,), ()), ((3.0,), (5.0,)),
                                         ((3.0, 7.0), (5.0,))])
def test_counts_known_number_of_doors(north, south):
    img = CAM.render(corridor([4.0], north, south), POSE, eye_height=0.3)
    assert detect_doors(img).count == len(north) + len(south)
    # lights are not mistaken for doors and vice versa
    assert detect_ceiling_lights(img).count == 1


def test_side_landmarks():
    w = corridor([], north_doors=(3.0,), south_doors=(8.0,), open_doors=("s0",))
    left = np.pi / 2
    assert classify_side(SIDE.render(w, (3.5, 1.0, 0.0), pan=left)) == DOOR
    assert classify_side(SIDE.render(w, (6.0, 1.0, 0.0), pan=left)) == WALL
    assert classify_side(SIDE.render(w, (6.0, 1.3, 0.0), pan=-left)) == WALL
    # an open door shows the room behind it: nothing near on that side
    assert classify_side(SIDE.render(w, (8.5, 1.0, 0.0), pan=-left)) == OPEN


def test_no_detections_and_bad_input():
    black = np.zeros((48, 64, 3), np.uint8)
    assert detect_ceiling_lights(black).count == 0
    assert detect_doors(black).count == 0
    assert detect_doors(black).boxes.shape == (0, 4)
    with pytest.raises(ValueError, match="uint8"):
        detect_doors(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="uint8"):
        detect_ceiling_lights(np.zeros((4, 4, 3), float))
    out = draw_detections(black, detect_ceiling_lights(black), None, scale=2)
    assert out.shape == (96, 128, 3)
