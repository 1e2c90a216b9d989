"""Paper H: its reference, its notebook and the registry entry of every item."""

from __future__ import annotations

from dataclasses import replace

from repro.experiments.humanoid import items_perception as P1
from repro.experiments.humanoid import items_walking as P2
from repro.experiments.humanoid.perception import HumanoidConfig
from repro.experiments.humanoid.walking import WalkConfig
from repro.registry import Control, Item, Paper

#: the negative control of H-F7 and H-C1: Algorithm 1 without lines 5-8 (turn to the target)
IGNORES_POINTS = Control(config=lambda c: replace(c, compare=("target", "centroid")))

PAPER = Paper(
    letter="H",
    notebook="05_humanoid_persistent_localization",
    short="Martínez, Castelán, Arechavaleta: persistent visual localization of a humanoid robot",
    authors="Pablo A. Martínez, Mario Castelán, Gustavo Arechavaleta",
    title="Vision Based Persistent Localization of a Humanoid Robot for Locomotion Tasks",
    venue="International Journal of Applied Mathematics and Computer Science 26(3)",
    year=2016,
    from_text="title; the authors as in notebook 05; references up to 2016",
)

ITEMS = (
    Item(
        "H-T1", compute=P1.h_t1, config=HumanoidConfig, n_seeds=1, seconds=1,
        figure="H-T1_goodness",
        caption=("humanoid, Table 1: eccentricity, dispersion, population and goodness of three "
                 "views"),
    ),
    Item("H-T1-sim", compute=P1.h_t1_sim, config=HumanoidConfig, n_seeds=1, seconds=1),
    Item(
        "H-F1", compute=P2.h_f1, config=WalkConfig, n_seeds=24, seconds=15,
        figure="H-F1_open_loop_walks",
        caption="humanoid, Fig. 1: open-loop straight walks with foot slippage lose localization",
    ),
    Item(
        "H-F2", compute=P1.h_f2, config=HumanoidConfig, n_seeds=1, seconds=1,
        control=Control(config=lambda c: replace(c, directions="random")),
        figure="H-F2_directions",
        caption="humanoid, Fig. 2: promising directions in two scenarios",
    ),
    Item(
        "H-F3", compute=P1.h_f3, config=HumanoidConfig, n_seeds=1, seconds=1,
        figure="H-F3_weights",
        caption=("humanoid, Fig. 3: choosing the weights, criteria against the distance to a point"
                 " cloud"),
    ),
    Item(
        "H-F4", compute=P1.h_f4, config=HumanoidConfig, n_seeds=1, seconds=1,
        control=Control(config=lambda c: replace(c, dispersion="covariance")),
        figure="H-F4_predicted_views",
        caption="humanoid, Fig. 4: predicted views with eccentricity line and dispersion ellipse",
    ),
    Item(
        "H-F7", compute=P2.h_f7, config=WalkConfig, n_seeds=20, seconds=60,
        control=IGNORES_POINTS, animation="H-F7_walk.gif",
        figure="H-F7_trajectories",
        caption=("humanoid, Fig. 7: target reaching and circle tracking, persistent vs centroid "
                 "controller"),
    ),
    Item("H-M1", compute=P1.h_m1, config=HumanoidConfig, n_seeds=100, seconds=2),
    Item("H-C1", compute=P2.h_c1, config=WalkConfig, n_seeds=20, seconds=60,
         control=IGNORES_POINTS),
    Item("H-WPG", compute=P2.h_wpg, config=WalkConfig, n_seeds=1, seconds=2),
)
