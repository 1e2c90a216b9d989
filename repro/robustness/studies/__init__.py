"""The robustness study of each paper: its open choices and seed counts, one module per paper.

Each module defines ``STUDY`` (a factory of its :class:`repro.robustness.core.Study`): the
claims it recomputes, the choices the notebook states as "Reconstruction:" or "our choice"
with the values tried, and the seed counts. Studies recompute each item through the item's
registry function (:func:`repro.registry.compute`), so no analysis is written twice; a study
not yet moved to that form still names its trials and analyses (``parts`` and
``summarise``).

Seed counts are below the notebooks' where the 30-minute budget of ``make robustness`` on a
2-core machine requires it; each study's ``deviation`` note says so and ``REPRO_SCALE``
multiplies them.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable

from repro import registry
from repro.robustness.core import Study


def _modules() -> dict[str, str]:
    """paper letter -> module of its study, from the registry (in tutorial order): the study
    of the paper whose experiment package is ``repro.experiments.<name>`` is
    ``repro.robustness.studies.<name>``; a paper without one has no entry."""
    out = {}
    for letter, package in registry.PAPERS:
        name = package.rsplit(".", 1)[1]
        if importlib.util.find_spec(f"{__name__}.{name}") is not None:
            out[letter] = name
    return out


#: paper letter -> module of its study
MODULES = _modules()


def _factory(letter: str) -> Callable[[], Study]:
    def make() -> Study:
        mod = importlib.import_module(f"repro.robustness.studies.{MODULES[letter]}")
        return mod.STUDY()

    make.__name__ = make.__qualname__ = f"study_{letter}"
    return make


STUDIES: dict[str, Callable[[], Study]] = {L: _factory(L) for L in MODULES}
