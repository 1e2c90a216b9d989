"""The registry of papers and items: one place from which every list of the companion is derived.

Each paper's experiment package declares, in its ``items`` module, a :class:`Paper` (its full
reference and its notebook) and a tuple of :class:`Item` (every item ID of the paper: the
function that computes its results dict, the config and seed count the notebook uses, its
figure and gallery caption, and the negative control of its rule). :data:`PAPERS` lists the
packages in tutorial order; nothing else in the companion keeps a list of letters or items:
the reproduction table's order, the README's notebook table and gallery, the book's chapters,
gallery and papers page, ``repro item --list`` and the robustness studies all read this.

Adding a paper is one line here plus its package (CONTRIBUTING.md, "Adding a paper").

An item's function has the signature ``compute(config, n_seeds) -> dict``: it runs the trials
(through :func:`repro.runner.run_trials`) and returns exactly what ``results/<ITEM>.json``
records. The notebook calls it and plots; the robustness study calls it with a varied config;
``repro item ID`` calls it from the command line; a test calls it at a small seed count. Runs
shared by several items (the same sweep read by P-F3, P-F4 and P-C1) go through
:func:`shared`, so the second item reuses the first one's trials within a process.
"""

from __future__ import annotations

import functools
import importlib
import re
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

#: (letter, package) of every paper, in tutorial order (the notebooks' numbers). The package's
#: ``items`` module defines ``PAPER`` and ``ITEMS``.
PAPERS: tuple[tuple[str, str], ...] = (
    ("W", "repro.experiments.worlds"),
    ("M", "repro.experiments.martin"),
    ("K", "repro.experiments.krose"),
    ("P", "repro.experiments.porta"),
    ("T", "repro.experiments.kluge"),
    ("H", "repro.experiments.humanoid"),
)


class RegistryError(ValueError):
    """An item or paper is unknown, or a declaration is malformed."""


@dataclass(frozen=True)
class Paper:
    """One paper (or, for ``W``, the foundation chapter) and its notebook.

    ``short`` names the paper in tables ("Martín, Matellán, Cañas, Agüero: topological Markov
    localization of a legged robot"); ``from_text`` says which fields of the reference the
    paper text itself prints (the others come from the published record).
    """

    letter: str
    notebook: str  # stem under notebooks/, e.g. "03_entropy_action_selection"
    short: str
    authors: str = ""
    title: str = ""
    venue: str = ""
    year: int | None = None
    from_text: str = ""

    @property
    def is_paper(self) -> bool:
        """False for the foundation chapter (no reference, no table rows)."""
        return bool(self.title)


@dataclass(frozen=True)
class Control:
    """The negative control of an item's rule: a plausible wrong reconstruction or a null
    method, computed by the item's own function with ``config(default_config)``.

    Its name and what it stands for are stated next to the rule (``"control"`` in the rule);
    the registry only says how to compute it. ``n_seeds``: the seed count (default: the
    item's)."""

    config: Callable[[Any], Any]
    n_seeds: int | None = None


@dataclass(frozen=True)
class Item:
    """One item ID of a paper (a figure, a table or a claim).

    Parameters
    ----------
    id : str
        The item ID of ``PAPERS.md`` (``"P-C1"``).
    compute : callable or None
        ``compute(config, n_seeds) -> dict``: the results dict recorded as
        ``results/<ID>.json``. None for an item the notebook records without an item function
        (the foundation chapter's figures).
    config : callable or None
        The default config factory, as the notebook uses it.
    n_seeds : int
        The notebook's seed count for ``compute`` (before ``REPRO_SCALE``).
    figure : str or None
        The stem of its figure under ``figures/`` (``"P-C1_success"``), for the gallery.
    caption : str or None
        What the paper shows there (its caption, shortened), for the gallery.
    seconds : float
        Estimated run time of ``compute`` at the default seed count on one core (for
        ``repro item --list``), measured, not promised.
    control : Control or None
        How to compute the rule's negative control.
    animation : str or None
        A file under ``figures/`` (GIF or MP4) that shows the method at work.
    """

    id: str
    compute: Callable[[Any, int], dict] | None = None
    config: Callable[[], Any] | None = None
    n_seeds: int = 1
    figure: str | None = None
    caption: str | None = None
    seconds: float = 0.0
    control: Control | None = None
    animation: str | None = None
    extra: dict = field(default_factory=dict)

    @property
    def letter(self) -> str:
        return self.id.split("-", 1)[0]

    def default_config(self) -> Any:
        if self.config is None:
            raise RegistryError(f"{self.id}: no default config (not computed by an item "
                                "function)")
        return self.config()


# ------------------------------------------------------------------------------ lookups

def letters() -> tuple[str, ...]:
    """Paper letters in tutorial order."""
    return tuple(letter for letter, _ in PAPERS)


def _module(letter: str):
    for lt, pkg in PAPERS:
        if lt == letter:
            try:
                return importlib.import_module(f"{pkg}.items")
            except ImportError as exc:
                raise RegistryError(f"paper {letter}: cannot import {pkg}.items: {exc}") from exc
    raise RegistryError(f"no paper {letter!r}; papers: {', '.join(letters())}")


@functools.cache
def paper(letter: str) -> Paper:
    """The :class:`Paper` of ``letter``."""
    p = getattr(_module(letter), "PAPER", None)
    if not isinstance(p, Paper) or p.letter != letter:
        raise RegistryError(f"paper {letter}: its items module defines no PAPER with letter "
                            f"{letter!r}")
    return p


def papers() -> list[Paper]:
    """Every paper in tutorial order (the foundation chapter first)."""
    return [paper(letter) for letter in letters()]


@functools.cache
def paper_items(letter: str) -> tuple[Item, ...]:
    """The items of paper ``letter`` in table order, validated."""
    its = tuple(getattr(_module(letter), "ITEMS", ()))
    seen = set()
    for it in its:
        if not isinstance(it, Item):
            raise RegistryError(f"paper {letter}: ITEMS holds {type(it).__name__}, not Item")
        if it.letter != letter:
            raise RegistryError(f"paper {letter}: item {it.id} does not start with {letter}-")
        if it.id in seen:
            raise RegistryError(f"paper {letter}: item {it.id} declared twice")
        if it.compute is not None and it.config is None:
            raise RegistryError(f"{it.id}: an item function needs its default config")
        if (it.figure is None) != (it.caption is None):
            raise RegistryError(f"{it.id}: a gallery figure needs its caption and vice versa")
        seen.add(it.id)
    return tuple(sorted(its, key=lambda i: item_order(i.id)))


def items(letter: str | None = None) -> list[Item]:
    """Every item (of paper ``letter``), in table order."""
    return [it for lt in ([letter] if letter else letters()) for it in paper_items(lt)]


def item(item_id: str) -> Item:
    """The :class:`Item` ``item_id`` (one line naming the known IDs if there is none)."""
    letter = item_id.split("-", 1)[0]
    if letter not in letters():
        raise RegistryError(f"no item {item_id!r}: no paper {letter!r} (papers: "
                            f"{', '.join(letters())})")
    for it in paper_items(letter):
        if it.id == item_id:
            return it
    raise RegistryError(f"no item {item_id!r}; items of {letter}: "
                        f"{', '.join(i.id for i in paper_items(letter))}")


_KIND_RANK = {"T": 0, "F": 1, "A": 2, "M": 3, "C": 4}


def item_order(item_id: str) -> tuple:
    """Sort key: paper order (:data:`PAPERS`), then tables, figures, applications, methods
    and claims, by number."""
    order = letters()
    letter, _, rest = item_id.partition("-")
    m = re.match(r"([A-Z]+)(\d*)", rest)
    kind, num = (m.group(1), int(m.group(2)) if m.group(2) else 0) if m else (rest, 0)
    return (order.index(letter) if letter in order else len(order),
            _KIND_RANK.get(kind, 5), num, item_id)


# ------------------------------------------------------------------------------ running

def compute(item_id: str, config: Any = None, n_seeds: int | None = None) -> dict:
    """The results dict of ``item_id`` at ``config`` (default: the notebook's) and
    ``n_seeds`` (default: the notebook's, scaled by ``REPRO_SCALE``)."""
    from repro.runner import scaled

    it = item(item_id)
    if it.compute is None:
        raise RegistryError(f"{item_id}: has no item function (recorded by its notebook only)")
    cfg = it.default_config() if config is None else config
    return it.compute(cfg, scaled(it.n_seeds) if n_seeds is None else n_seeds)


def compute_control(item_id: str, config: Any = None, n_seeds: int | None = None) -> dict:
    """The results dict of ``item_id``'s negative control: the item's own function at its
    control's config (derived from ``config``, default the notebook's)."""
    from repro.runner import scaled

    it = item(item_id)
    if it.control is None:
        raise RegistryError(f"{item_id}: declares no negative control")
    cfg = it.default_config() if config is None else config
    n = n_seeds if n_seeds is not None else scaled(it.control.n_seeds or it.n_seeds)
    return compute(item_id, it.control.config(cfg), n)


# ------------------------------------------------------------------------------ shared runs

_SHARED: OrderedDict = OrderedDict()
SHARED_SIZE = 128  # sweeps kept per process (each a DataFrame of a few MB at most)


def shared(fn: Callable) -> Callable:
    """Memoise a sweep that several items read, per process, keyed by the function, the
    config's content hash (:func:`repro.runner.config_hash`) and the other arguments.

    The returned object is shared between callers: treat it as read-only (copy before
    changing a DataFrame)."""
    from repro.runner.keys import canonical

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        key = (fn.__module__, fn.__qualname__, canonical(args), canonical(kwargs))
        if key in _SHARED:
            _SHARED.move_to_end(key)
            return _SHARED[key]
        value = fn(*args, **kwargs)
        _SHARED[key] = value
        while len(_SHARED) > SHARED_SIZE:
            _SHARED.popitem(last=False)
        return value

    wrapper.cache_clear = _SHARED.clear  # type: ignore[attr-defined]
    return wrapper
