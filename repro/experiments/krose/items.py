"""Paper K: its reference, its notebook and the registry entry of every item.

``seconds``: CPU time of ``repro item ID`` at the notebook's config on one core (this
machine, each item in a fresh process: it renders the training set and the test runs it
needs); the notebook shares those between items.
"""

from __future__ import annotations

from dataclasses import replace

from repro.experiments.krose import records
from repro.experiments.krose.config import KroseConfig
from repro.registry import Control, Item, Paper


def _random(cfg: KroseConfig) -> KroseConfig:
    """K-C1's control: a random orthonormal projection of the same q instead of the fit."""
    return replace(cfg, projection="random")


def _uninformative(cfg: KroseConfig) -> KroseConfig:
    """K-F3's and K-M2's control: every feature 0, so p(y | x) is the same everywhere."""
    return replace(cfg, observation="none")


PAPER = Paper(
    letter="K",
    notebook="02_omnidirectional_appearance",
    short="Kröse, Vlassis, Bunschoten: omnidirectional vision for appearance-based localization",
    authors="Ben J. A. Kröse, Nikos Vlassis, Roland Bunschoten",
    title="Omnidirectional Vision for Appearance-Based Robot Localization",
    venue=("In G. D. Hager, H. I. Christensen, H. Bunke, R. Klein (eds.), Sensor Based Intelligent"
           " Robots, Lecture Notes in Computer Science 2238, Springer, pp. 39-50"),
    year=2002,
    from_text="authors, title, volume, pages and year (the text's page header)",
)

ITEMS = (
    Item(
        "K-F1", compute=records.k_f1, config=KroseConfig, n_seeds=1, seconds=2,
        figure="K-F1_eigenimages",
        caption="Kröse, section 3: eigenimages of the panoramic training set and the variance kept",
    ),
    Item(
        "K-F2", compute=records.k_f2, config=KroseConfig, n_seeds=8, seconds=10,
        figure="K-F2_risk_vs_q",
        caption=("Kröse, section 5: expected localization error against the number of features, "
                 "PCA vs supervised"),
    ),
    Item(
        "K-F3", compute=records.k_f3, config=KroseConfig, n_seeds=8, seconds=12,
        control=Control(config=_uninformative),
        figure="K-F3_kernel_width",
        caption="Kröse, section 5: the effect of the kernel width $h$",
    ),
    Item("K-M1", compute=records.k_m1, config=KroseConfig, n_seeds=1, seconds=7,
         extra={"digits": 16}),
    Item("K-M2", compute=records.k_m2, config=KroseConfig, n_seeds=8, seconds=20,
         control=Control(config=_uninformative), animation="K-M2_posterior.gif"),
    Item(
        "K-C1", compute=records.k_c1, config=KroseConfig, n_seeds=8, seconds=13,
        control=Control(config=_random),
        figure="K-C1_supervised_vs_pca",
        caption="Kröse, abstract: the supervised projection localizes better than PCA",
    ),
    Item("K-C1/deciding", compute=records.k_c1_deciding, config=KroseConfig, n_seeds=8,
         seconds=32),
)
