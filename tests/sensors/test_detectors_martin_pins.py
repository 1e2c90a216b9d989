"""Martín et al.'s detectors (repro.sensors.detectors_martin) pinned on synthetic images at the
exact thresholds: bright pixels >= min_value in the rows above the horizon, connected with
8-connectivity; door regions at least min_height tall and min_aspect x their width tall that
reach below the horizon; the central band of a side image and its floor test (value < 150 and
saturation < 90, strict); OPEN below open_depth, then DOOR above door_frac (both strict)."""

import cv2
import numpy as np
import pytest

import repro.sensors.detectors_martin as dm
from repro.sensors.detectors_martin import (
    DOOR,
    DOOR_HSV_HI,
    DOOR_HSV_LO,
    OPEN,
    WALL,
    classify_side,
    detect_ceiling_lights,
    detect_doors,
    door_mask,
    draw_detections,
    side_features,
)

DOOR_RGB = (150, 75, 30)  # the office world's door colour: HSV (11, 204, 150)
GREY = (100, 100, 100)  # floor: value 100 < 150, saturation 0 < 90
WALL_RGB = (200, 200, 190)


def _img(h, w, color=(0, 0, 0)):
    return np.tile(np.array(color, np.uint8), (h, w, 1))


# ---------------------------------------------------------------------------------- lights
def test_light_threshold_is_inclusive_on_every_channel():
    img = _img(10, 12)
    img[1, 1] = (235, 235, 235)  # counts
    img[1, 5] = (234, 255, 255)  # one channel below: does not
    img[1, 9] = (255, 234, 255)
    img[3, 9] = (255, 255, 234)
    det = detect_ceiling_lights(img)
    assert det.count == 1
    np.testing.assert_array_equal(det.boxes, [[1, 1, 1, 1]])
    assert detect_ceiling_lights(img, min_value=234).count == 4


@pytest.mark.parametrize("h", [9, 10])
def test_lights_only_count_above_the_horizon(h):
    """Rows 0 .. (h + 1) // 2 - 1 are searched (the centre row of an odd image included)."""
    last = (h + 1) // 2 - 1
    img = _img(h, 8)
    img[last, 2] = 255
    img[last + 1, 5] = 255
    det = detect_ceiling_lights(img)
    np.testing.assert_array_equal(det.boxes, [[2, last, 1, 1]])


def test_lights_are_8_connected_and_filtered_by_area():
    img = _img(12, 12)
    img[1, 1] = img[2, 2] = 255  # diagonal neighbours: one blob of area 2
    img[1, 6] = 255  # area 1
    det = detect_ceiling_lights(img)
    assert det.count == 2
    assert sorted(map(tuple, det.boxes)) == [(1, 1, 2, 2), (6, 1, 1, 1)]
    np.testing.assert_array_equal(detect_ceiling_lights(img, min_area=2).boxes, [[1, 1, 2, 2]])
    assert detect_ceiling_lights(img, min_area=3).count == 0
    assert detect_ceiling_lights(_img(12, 12)).boxes.shape == (0, 4)


# ----------------------------------------------------------------------------------- doors
def test_door_colour_window():
    np.testing.assert_array_equal(DOOR_HSV_LO, [5, 140, 25])
    np.testing.assert_array_equal(DOOR_HSV_HI, [20, 255, 255])
    # the door colour under the renderer's shading (darker with distance) stays in the window
    shades = np.array([[np.rint(np.array(DOOR_RGB) * s) for s in np.linspace(0.25, 1.0, 16)]],
                      np.uint8)
    assert door_mask(shades).all()
    # each bound, inclusive: HSV pixels converted to RGB and back land on the same HSV here
    probe = np.array([[[5, 200, 150], [20, 200, 150], [4, 200, 150], [22, 200, 150],
                       [11, 140, 150], [11, 130, 150], [11, 204, 25], [11, 204, 20]]],
                     np.uint8)
    rgb = cv2.cvtColor(probe, cv2.COLOR_HSV2RGB)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    expect = np.all((hsv >= DOOR_HSV_LO) & (hsv <= DOOR_HSV_HI), axis=2)
    np.testing.assert_array_equal(door_mask(rgb), expect)
    assert expect[0, :2].all() and not expect[0, 2:4].any()


def _door_scene(h, w, boxes):
    img = _img(h, w, GREY)
    for x, y, bw, bh in boxes:
        img[y:y + bh, x:x + bw] = DOOR_RGB
    return img


def test_door_minimum_height_is_inclusive():
    img = _door_scene(20, 30, [(2, 10, 1, 3), (10, 10, 1, 2)])
    np.testing.assert_array_equal(detect_doors(img).boxes, [[2, 10, 1, 3]])
    # a rejected region before an accepted one (components in scan order) does not end it
    first = _door_scene(20, 30, [(0, 10, 10, 3), (12, 10, 1, 2), (20, 10, 1, 3)])
    np.testing.assert_array_equal(detect_doors(first, min_area=2).boxes, [[20, 10, 1, 3]])
    assert detect_doors(img, min_height=4).count == 0
    assert detect_doors(img, min_height=2).count == 1  # the 1 x 2 region: area 2 < 3
    assert detect_doors(img, min_height=2, min_area=2).count == 2


def test_door_must_reach_below_the_horizon():
    # h = 20: horizon at row 9.5; a region ending on row 9 is above it, one ending on 10 is not
    img = _door_scene(20, 30, [(2, 5, 2, 5), (10, 6, 2, 5)])
    np.testing.assert_array_equal(detect_doors(img).boxes, [[10, 6, 2, 5]])
    # h = 21: horizon on row 10, a region ending there stands on the floor
    img = _door_scene(21, 30, [(2, 6, 2, 5)])
    np.testing.assert_array_equal(detect_doors(img).boxes, [[2, 6, 2, 5]])


def test_door_shape_rule_keeps_height_at_least_min_aspect_width():
    # kept if hh >= min_aspect * w (inclusive): 5 wide needs 6 rows at the default 1.2
    img = _door_scene(20, 40, [(1, 8, 5, 6), (15, 8, 5, 5), (25, 10, 10, 4)])
    np.testing.assert_array_equal(detect_doors(img).boxes, [[1, 8, 5, 6]])
    np.testing.assert_array_equal(detect_doors(img, min_aspect=1.0).boxes,
                                  [[1, 8, 5, 6], [15, 8, 5, 5]])
    # min_aspect decides alone: 0.4 keeps the 10 x 4 face too, 1.3 drops the 5 x 6 region
    assert detect_doors(img, min_aspect=0.4).count == 3
    assert detect_doors(img, min_aspect=1.3).count == 0
    # the area floor is inclusive: area 30 kept at min_area 30, dropped at 31
    assert detect_doors(img, min_area=30).count == 1
    assert detect_doors(img, min_area=31).count == 0
    none = detect_doors(_img(20, 40, GREY)).boxes
    assert none.shape == (0, 4) and none.dtype == int


def test_a_door_cut_by_the_top_of_the_image_is_kept_down_to_face_aspect():
    # a face-on door close by: the image cuts its top; at least face_aspect (0.4) x w tall
    img = _door_scene(20, 80, [(1, 0, 15, 12), (20, 0, 30, 11)])  # 12 >= 0.4 x 15; 11 < 12
    np.testing.assert_array_equal(detect_doors(img).boxes, [[1, 0, 15, 12]])
    assert detect_doors(img, face_aspect=0.3).count == 2  # 11 >= 0.3 x 30: both wide faces
    assert detect_doors(img, face_aspect=0.81).count == 0  # 12 < 0.81 * 15
    # the same 15 x 12 region one row lower is not cut: the upright rule alone decides it
    low = _door_scene(20, 40, [(1, 1, 15, 12)])
    assert detect_doors(low).count == 0 and detect_doors(low, min_aspect=0.8).count == 1


# ------------------------------------------------------------------------- side landmarks
def _side(h=20, w=20, floor_from=15, door_cols=(), floor=GREY):
    img = _img(h, w, WALL_RGB)
    img[floor_from:] = floor
    for c in door_cols:
        img[:floor_from, c] = DOOR_RGB
    return img


def test_side_features_floor_depth_and_door_fraction():
    # h = 20: horizon 9.5, search from row 10; floor from row 15 -> 5.5 rows below the horizon
    frac, depth = side_features(_side())
    assert frac == 0.0
    assert depth == pytest.approx(5.5 / 20, abs=1e-15)
    # central band of 0.4 x 20 columns: columns 6 .. 13; door pixels outside do not count
    assert side_features(_side(door_cols=(5, 14)))[0] == 0.0
    frac, _ = side_features(_side(door_cols=(6, 13)))
    assert frac == pytest.approx(2 * 15 / (8 * 20))
    assert side_features(_side(door_cols=(5,)), band=0.5)[0] == pytest.approx(15 / (10 * 20))
    # band 0: the one centre column, round(w / 2)
    assert side_features(_side(door_cols=(10,)), band=0.0)[0] == pytest.approx(15 / 20)
    assert side_features(_side(door_cols=(9, 11)), band=0.0)[0] == 0.0
    # floor everywhere below the horizon: depth 0.5 rows
    assert side_features(_side(floor_from=10))[1] == pytest.approx(0.5 / 20)
    # no floor at all: the boundary is the bottom row + 1
    assert side_features(_side(floor_from=20))[1] == pytest.approx(10.5 / 20)


def test_side_floor_test_is_strict_on_value_and_saturation():
    assert side_features(_side(floor=(149, 149, 149)))[1] == pytest.approx(5.5 / 20)
    assert side_features(_side(floor=(150, 150, 150)))[1] == pytest.approx(10.5 / 20)
    assert side_features(_side(floor=(85, 56, 56)))[1] == pytest.approx(5.5 / 20)  # S 87
    assert side_features(_side(floor=(85, 55, 55)))[1] == pytest.approx(10.5 / 20)  # S 90
    assert side_features(_side(floor=(150, 150, 150)), floor_value=151)[1] == pytest.approx(
        5.5 / 20)
    assert side_features(_side(floor=(85, 55, 55)), floor_sat=91)[1] == pytest.approx(5.5 / 20)


def test_side_floor_depth_is_the_median_over_the_band_columns():
    img = _side()
    img[12:, 6:9] = GREY  # three of the eight band columns reach up to row 12
    assert side_features(img)[1] == pytest.approx(5.5 / 20)
    img[12:, 9:11] = GREY  # five of eight: the median is row 12
    assert side_features(img)[1] == pytest.approx(2.5 / 20)
    img = _side()
    img[12:, 6:10] = GREY  # four of eight: the median is midway
    assert side_features(img)[1] == pytest.approx(4.0 / 20)


@pytest.mark.parametrize("frac,depth,expected", [
    (0.9, 0.0999, OPEN), (0.9, 0.1, DOOR), (0.3, 0.1, WALL), (0.3001, 0.5, DOOR),
    (0.0, 0.2, WALL), (0.0, 0.05, OPEN)])
def test_classify_side_thresholds(monkeypatch, frac, depth, expected):
    monkeypatch.setattr(dm, "side_features", lambda img: (frac, depth))
    assert classify_side(None) == expected


def test_classify_side_on_images():
    assert classify_side(_side()) == WALL
    assert classify_side(_side(door_cols=range(20))) == DOOR
    assert classify_side(_side(floor_from=10)) == OPEN


def test_draw_detections_boxes_and_scale():
    img = _img(10, 10, GREY)
    img[0, 0] = (0, 0, 0)  # nearest-neighbour upscaling: a 2 x 2 black block, no blending
    out = draw_detections(img, lights=dm.Detection(np.array([[2, 2, 3, 3]])),
                          doors=dm.Detection(np.array([[6, 5, 2, 4]])), scale=2)
    assert tuple(out[0, 0]) == tuple(out[1, 1]) == (0, 0, 0) and tuple(out[0, 2]) == GREY
    assert tuple(out[3, 2]) == GREY and tuple(out[2, 3]) == GREY  # just outside the corner
    doors_only = draw_detections(_img(10, 10, GREY), doors=dm.Detection(np.array([[6, 5, 2, 4]])),
                                 scale=2)
    assert tuple(doors_only[9, 11]) == (0, 80, 255)
    assert out.shape == (20, 20, 3)
    assert tuple(out[3, 3]) == (0, 255, 0)  # (2 * 2 - 1, 2 * 2 - 1): top-left of the box
    assert tuple(out[10, 10]) == (0, 255, 0)  # (2 + 3) * 2: bottom-right
    assert tuple(out[9, 11]) == (0, 80, 255)
    assert tuple(out[18, 16]) == (0, 80, 255)
    assert tuple(out[6, 6]) == GREY  # inside a box: untouched
    np.testing.assert_array_equal(draw_detections(img), img)
