"""The shared figure style and savefig (repro.plotting.common)."""

import matplotlib.pyplot as plt
import pytest
from PIL import Image

from repro.plotting import common


def test_savefig_never_writes_below_the_minimum_dpi(tmp_path):
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    common.savefig(fig, "default", directory=tmp_path)
    common.savefig(fig, "low", dpi=80, directory=tmp_path)
    common.savefig(fig, "high", dpi=300, directory=tmp_path)
    plt.close(fig)
    dpis = {n: Image.open(tmp_path / f"{n}.png").info["dpi"][0] for n in ("default", "low", "high")}
    assert round(dpis["default"]) == round(dpis["low"]) == common.MIN_DPI >= 150
    assert round(dpis["high"]) == 300


def test_the_style_is_applied_and_legible_at_column_width():
    assert plt.rcParams["savefig.dpi"] == common.MIN_DPI
    fig, ax = plt.subplots(figsize=(common.COLUMN_INCHES, 3))
    ax.set_xlabel("x (m)")
    ax.set_title("title")
    fig.canvas.draw()  # tick labels exist after a draw
    assert common.smallest_font_px(fig) >= common.MIN_FONT_PX
    plt.close(fig)


def test_smallest_font_px_sees_a_tiny_label_and_a_too_wide_figure():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.text(0.5, 0.5, "tiny", fontsize=4)
    assert common.smallest_font_px(fig) < common.MIN_FONT_PX
    plt.close(fig)
    wide, ax = plt.subplots(figsize=(24, 3))
    ax.set_xlabel("label at the default size")
    assert common.smallest_font_px(wide) < common.MIN_FONT_PX  # shrunk to the column
    plt.close(wide)
    empty = plt.figure()
    assert common.smallest_font_px(empty) == float("inf")
    plt.close(empty)


def test_world_legend_names_what_the_worlds_have():
    from repro.paths import ROOT
    from repro.world import load_world

    corridor = load_world(ROOT / "data" / "worlds" / "corridor.json", seed=0)
    station = load_world(ROOT / "data" / "worlds" / "station.json", seed=0)
    labels = [h.get_label() for h in common.world_legend_handles([corridor, station],
                                                                 map_points=True)]
    assert labels[:4] == ["wall", "door (closed)", "door (open)", "poster"]
    assert {"pillar", "person", "ceiling light", "map points (3-D, on walls)"} <= set(labels)
    assert "desk object" not in labels  # neither world has one
    bare = [h.get_label() for h in common.world_legend_handles([station], people=False,
                                                               lights=False)]
    assert bare == ["wall", "pillar"]


def test_make_test_writes_an_animation_with_its_first_and_last_frame_only(tmp_path,
                                                                          monkeypatch):
    from PIL import Image

    from repro.plotting.common import ANIMATION_FRAMES_ENV, animation_frames, save_animation

    assert animation_frames([1, 2, 3, 4]) == [1, 2, 3, 4]  # unset: every frame
    monkeypatch.setenv(ANIMATION_FRAMES_ENV, "first-last")
    assert animation_frames([1, 2, 3, 4]) == [1, 4] and animation_frames([7]) == [7]
    drawn = []
    fig, ax = plt.subplots(figsize=(1, 1))
    path = save_animation(fig, lambda k: (drawn.append(k), ax.set_title(str(k))), range(5),
                          "tiny", dpi=20, directory=tmp_path)
    with Image.open(path) as gif:
        assert gif.n_frames == 2
    assert set(drawn) == {0, 4}  # the update function ran on both
    monkeypatch.setenv(ANIMATION_FRAMES_ENV, "2")
    with pytest.raises(ValueError, match="REPRO_ANIMATION_FRAMES must be 'first-last'"):
        animation_frames([1, 2])


def test_make_test_draws_every_figure_but_writes_no_file(tmp_path, monkeypatch):
    from matplotlib.artist import Artist

    from repro.plotting.common import FIGURE_FILES_ENV, figure_files, savefig

    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    assert figure_files()  # unset: files are written
    savefig(fig, "on", directory=tmp_path)
    assert (tmp_path / "on.png").is_file()
    monkeypatch.setenv(FIGURE_FILES_ENV, "off")
    savefig(fig, "off", directory=tmp_path)
    assert not (tmp_path / "off.png").exists()

    class Broken(Artist):  # an artist that fails to draw still fails with no file written
        def draw(self, renderer):
            raise RuntimeError("cannot draw")

    ax.add_artist(Broken())
    with pytest.raises(RuntimeError, match="cannot draw"):
        savefig(fig, "broken", directory=tmp_path)
    plt.close(fig)
    monkeypatch.setenv(FIGURE_FILES_ENV, "no")
    with pytest.raises(ValueError, match="REPRO_FIGURE_FILES must be 'on', 'off' or empty"):
        figure_files()
