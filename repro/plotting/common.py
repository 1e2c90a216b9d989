"""Shared plotting: the book's figure style, save figures by item ID, draw worlds from above,
scans and images.

Importing this module applies :data:`STYLE` (every notebook and figure function imports it
through :func:`savefig`): font sizes chosen so that a figure up to :data:`COLUMN_INCHES` wide
keeps its text at least :data:`MIN_FONT_PX` pixels high when the book shows it at the width of
its content column (:data:`COLUMN_PX`). :func:`smallest_font_px` measures that for a figure.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from repro.paths import ROOT, figures_dir

FIGURES = ROOT / "figures"
#: Saved figures have at least this many dots per inch (the companion's standard).
MIN_DPI = 150
#: Width in pixels of the book's content column at a 1280 px window (``book/_static/book.css``).
COLUMN_PX = 900
#: The widest figure whose text stays legible at the column's width with :data:`STYLE`.
COLUMN_INCHES = 8.0
#: The smallest text height, in pixels at the column's width, that :func:`smallest_font_px`
#: calls legible.
MIN_FONT_PX = 9.0
#: The shared figure style (matplotlib rcParams), applied on import.
STYLE = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 9,
    "legend.title_fontsize": 9,
    "figure.titlesize": 11,
    "savefig.dpi": MIN_DPI,
    "savefig.bbox": "tight",
}


def use_style() -> None:
    """Apply :data:`STYLE` to matplotlib's defaults (done on import of this module)."""
    mpl.rcParams.update(STYLE)


use_style()


def smallest_font_px(fig, column_px: float = COLUMN_PX) -> float:
    """The height in pixels of the smallest visible text of ``fig`` when the figure is shown
    ``column_px`` wide (or at its own size at :data:`MIN_DPI`, if that is narrower): what a
    reader of the book sees. ``inf`` for a figure without text."""
    width_in = fig.get_size_inches()[0]
    px_per_in = min(MIN_DPI, column_px / width_in)
    sizes = [t.get_fontsize() for t in fig.findobj(mpl.text.Text)
             if t.get_visible() and t.get_text().strip()]
    return min(sizes) / 72 * px_per_in if sizes else float("inf")


def figure_path(name: str, directory: Path | None = None) -> Path:
    """Where :func:`savefig` writes the figure ``name`` (see :mod:`repro.paths`)."""
    return (figures_dir() if directory is None else Path(directory)) / f"{name}.png"


FIGURE_FILES_ENV = "REPRO_FIGURE_FILES"


def figure_files() -> bool:
    """Whether :func:`savefig` writes files: yes unless ``$REPRO_FIGURE_FILES=off`` (set by
    ``make test``, whose figures would go to a temporary directory and be deleted unread);
    ``on`` or unset: yes; any other value is refused with one line."""
    raw = os.environ.get(FIGURE_FILES_ENV, "").strip()
    if raw not in ("", "on", "off"):
        raise ValueError(f"{FIGURE_FILES_ENV} must be 'on', 'off' or empty, got {raw!r}")
    return raw != "off"


def savefig(fig, name: str, *, dpi: int = MIN_DPI, directory: Path | None = None) -> None:
    """Save ``fig`` as ``figures/<name>.png`` with no timestamp metadata (reproducible bytes).

    ``dpi`` below :data:`MIN_DPI` is raised to it: every saved figure has at least 150 dots per
    inch. Returns nothing, so that a notebook cell ending in ``savefig(...)`` shows only the
    figure; :func:`figure_path` gives the file's path. Under ``$REPRO_FIGURE_FILES=off``
    (:func:`figure_files`) every artist of ``fig`` is drawn, without pixels, and no file is
    written: an artist that cannot draw still fails here.
    """
    if not figure_files():
        fig.draw_without_rendering()
        return
    path = figure_path(name, directory)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=max(dpi, MIN_DPI), bbox_inches="tight", metadata={"Software": None})


def _rgb(c) -> tuple:
    return tuple(np.asarray(c, float) / 255.0)


def draw_world(world, ax=None, *, people: bool = True, lights: bool = True,
               map_points: bool = False, labels: bool = False):
    """Draw a world from above: walls, doors (open dashed), posters, objects, lights, people."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4))
    seg = world.segments()
    for i in range(len(seg)):
        kind = seg.kind[i]
        lw = {"wall": 2.0, "door": 3.0, "poster": 4.0, "door_frame": 3.0}.get(kind, 1.5)
        ax.plot([seg.a[i, 0], seg.b[i, 0]], [seg.a[i, 1], seg.b[i, 1]],
                color=_rgb(seg.color[i]) if kind != "wall" else "0.2", lw=lw,
                solid_capstyle="butt")
    for d in world.doors:
        if d.is_open:
            ax.plot([d.a[0], d.b[0]], [d.a[1], d.b[1]], ls=":", color=_rgb(d.color), lw=1.5)
        if labels:
            m = (d.a + d.b) / 2
            ax.annotate(d.name, m, fontsize=6, ha="center")
    cir = world.circles()
    for i in range(len(cir)):
        if cir.kind[i] == "person" and not people:
            continue
        ax.add_patch(Circle(cir.center[i], cir.radius[i], color=_rgb(cir.color[i]),
                            alpha=0.8 if cir.kind[i] == "person" else 1.0))
    if lights and len(world.lights):
        ax.scatter(world.lights[:, 0], world.lights[:, 1], marker="*", s=40, color="gold",
                   edgecolor="0.4", lw=0.5, zorder=3, label="ceiling light")
    if map_points and len(world.map_points):
        ax.scatter(world.map_points[:, 0], world.map_points[:, 1], s=4, color="tab:purple",
                   label="map points")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return ax


def world_legend_handles(worlds, *, people: bool = True, lights: bool = True,
                         map_points: bool = False) -> list:
    """Legend entries for what :func:`draw_world` draws in ``worlds`` (walls, closed and
    open doors, posters, desk objects, pillars, people, ceiling lights, map points), each in
    the first colour it has there; kinds the worlds do not have are left out."""
    from matplotlib.lines import Line2D

    found: dict[str, tuple] = {}
    for w in worlds:
        seg, cir = w.segments(), w.circles()
        for i in range(len(seg)):
            found.setdefault(seg.kind[i], _rgb(seg.color[i]))
        for d in w.doors:
            found.setdefault("door_open" if d.is_open else "door", _rgb(d.color))
        for i in range(len(cir)):
            found.setdefault(cir.kind[i], _rgb(cir.color[i]))
        if len(w.lights):
            found.setdefault("light", "gold")
        if len(w.map_points):
            found.setdefault("map_point", "tab:purple")
    line = lambda c, lw, ls="-", label="": Line2D([], [], color=c, lw=lw, ls=ls,  # noqa: E731
                                                 label=label)
    dot = lambda c, m, s, label, **kw: Line2D([], [], ls="", marker=m, ms=s,  # noqa: E731
                                              color=c, label=label, **kw)
    entries = {
        "wall": lambda c: line("0.2", 2.0, label="wall"),
        "door": lambda c: line(c, 3.0, label="door (closed)"),
        "door_open": lambda c: line(c, 1.5, ":", label="door (open)"),
        "poster": lambda c: line(c, 4.0, label="poster"),
        "object": lambda c: dot(c, "s", 7, "desk object"),
        "pillar": lambda c: dot(c, "o", 9, "pillar"),
        "person": lambda c: dot(c, "o", 8, "person", alpha=0.8),
        "light": lambda c: dot(c, "*", 11, "ceiling light", markeredgecolor="0.4"),
        "map_point": lambda c: dot(c, ".", 6, "map points (3-D, on walls)"),
    }
    skip = {"person"} if not people else set()
    skip |= {"light"} if not lights else set()
    skip |= {"map_point"} if not map_points else set()
    return [make(found[k]) for k, make in entries.items() if k in found and k not in skip]


def draw_pose(ax, pose, *, color="tab:red", size=0.4, label=None):
    """An arrow for a pose (x, y, theta)."""
    x, y, th = pose
    ax.arrow(x, y, size * np.cos(th), size * np.sin(th), width=size * 0.08, color=color,
             length_includes_head=True, label=label, zorder=5)
    return ax


def draw_rays(ax, pose, ranges, angles, *, max_range=None, color="tab:red", every: int = 1):
    """Laser beams from ``pose``; max-range beams faint."""
    x, y, th = pose
    for r, a in list(zip(ranges, angles, strict=True))[::every]:
        faint = max_range is not None and r >= max_range
        ax.plot([x, x + r * np.cos(th + a)], [y, y + r * np.sin(th + a)], color=color,
                lw=0.3, alpha=0.15 if faint else 0.5)
    return ax


def animation_path(name: str, directory: Path | None = None) -> Path:
    """Where :func:`save_animation` writes the animation ``name`` (``figures/<name>.gif``)."""
    return (figures_dir() if directory is None else Path(directory)) / f"{name}.gif"


#: ``$REPRO_ANIMATION_FRAMES=first-last`` (set by ``make test``, whose outputs are thrown
#: away): an animation is written with its first and last frame only, so that every update
#: function and the writer still run, at a tenth of the cost
ANIMATION_FRAMES_ENV = "REPRO_ANIMATION_FRAMES"


def animation_frames(frames: list) -> list:
    """``frames``, or its first and last only under ``$REPRO_ANIMATION_FRAMES=first-last``
    (unset or empty: all); any other value is refused with one line."""
    raw = os.environ.get(ANIMATION_FRAMES_ENV, "").strip()
    if not raw:
        return frames
    if raw != "first-last":
        raise ValueError(f"{ANIMATION_FRAMES_ENV} must be 'first-last' or empty, got {raw!r}")
    return frames[:1] + frames[1:][-1:]


def save_animation(fig, update, frames, name: str, *, fps: int = 6, dpi: int = 100,
                   directory: Path | None = None) -> Path:
    """Save a small GIF of ``fig`` as ``figures/<name>.gif`` and return its path.

    ``update(frame)`` redraws the figure for each element of ``frames`` (as for
    :class:`matplotlib.animation.FuncAnimation`); the GIF is written with matplotlib's Pillow
    writer from the lock, frame by frame, so the same frames give the same bytes. The figure
    is closed afterwards. Keep animations small (tens of frames, a few hundred kB): they are
    stored in the repository and shown in the book.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    frames = list(frames)
    if not frames:
        raise ValueError(f"save_animation {name!r}: no frames")
    frames = animation_frames(frames)
    path = animation_path(name, directory)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim = FuncAnimation(fig, update, frames=frames, blit=False, repeat=False)
    tmp = path.with_name(f".{path.name}.tmp.gif")
    anim.save(tmp, writer=PillowWriter(fps=fps), dpi=dpi)
    tmp.replace(path)
    plt.close(fig)
    return path
