"""Paper M: its reference, its notebook and the registry entry of every item.

The item functions are in :mod:`repro.experiments.martin.analysis`; each item's config is the
notebook's :class:`~repro.experiments.martin.analysis.NotebookConfig`. The seed count of M-SM
and M-F5/F6 is the number of labelled renders per state. ``seconds``: CPU seconds of each
item computed alone at its default (sweeps shared with another item counted in both),
measured with the notebook's cells on a loaded two-core machine.
"""

from __future__ import annotations

from dataclasses import replace

from repro.experiments.martin import analysis as A
from repro.registry import Control, Item, Paper


def _chance_detector(c: A.NotebookConfig) -> A.NotebookConfig:
    """M-C1 / M-F7 control: the detector stops at random, once per node boundary on average
    (10 walks: its accuracy is far enough from ours that more seeds would not change the
    verdict, and they would cost the notebook's time budget)."""
    return replace(c, martin=replace(c.martin, stop_rule="chance"))


def _no_motion(c: A.NotebookConfig) -> A.NotebookConfig:
    """M-F9/F10 control: the filters skip the movement step (eq 4), on the same walks."""
    return replace(c, filter="no motion", ablations=False)


def _no_observations(c: A.NotebookConfig) -> A.NotebookConfig:
    """M-F12/F13 control: the filters skip the observation step (eq 9), on the same walks."""
    return replace(c, filter="no observations", ablations=False)


def _shuffled_counts(c: A.NotebookConfig) -> A.NotebookConfig:
    """M-F5/F6 control: each render gets the detected counts of another render."""
    return replace(c, counts="shuffled")


PAPER = Paper(
    letter="M",
    notebook="01_markov_legged",
    short="Martín, Matellán, Cañas, Agüero: topological Markov localization of a legged robot",
    authors="Francisco Martín, Vicente Matellán, José María Cañas, Carlos Agüero",
    title="Visual Based Localization of a Legged Robot with a topological representation",
    venue="In H. Yussof (ed.), Robot Localization and Map Building, InTech",
    year=2010,
    from_text="authors, title, affiliations (Rey Juan Carlos University, León University)",
)

ITEMS = (
    Item(
        "M-T1", compute=A.m_t1, config=A.NotebookConfig, n_seeds=1, seconds=0.5,
        figure="M-T1_action_model",
        caption="Martín, Table 1: uncertainty in action execution",
    ),
    Item(
        "M-F2", compute=A.m_f2, config=A.NotebookConfig, n_seeds=1, seconds=1,
        figure="M-F2_map_nodes_states",
        caption=("Martín, Fig. 2: the set of states is built from the map and its node "
                 "decomposition"),
    ),
    Item(
        "M-F5/F6", compute=A.m_f5_f6, config=A.NotebookConfig, n_seeds=10, seconds=16,
        control=Control(config=_shuffled_counts),
        figure="M-F5_F6_detections",
        caption="Martín, Fig. 5: detecting 6 ceiling lights and 8 doors",
    ),
    Item(
        "M-F7", compute=A.m_f7, config=A.NotebookConfig, n_seeds=20, seconds=27,
        control=Control(config=_chance_detector, n_seeds=10),
        figure="M-F7_state_changes",
        caption=("Martín, Fig. 7: correct (blue circles) and incorrect (red boxes) state-change "
                 "detections"),
    ),
    Item(
        "M-F9/F10", compute=A.m_f9_f10, config=A.NotebookConfig, n_seeds=20, seconds=75,
        control=Control(config=_no_motion), animation="M-F9_F10_belief.gif",
        figure="M-F9_F10_unknown_start",
        caption="Martín, Figs. 8-10: unknown initial position, error and entropy of Bel",
    ),
    Item(
        "M-F12/F13", compute=A.m_f12_f13, config=A.NotebookConfig, n_seeds=20, seconds=75,
        control=Control(config=_no_observations),
        figure="M-F12_F13_known_start",
        caption="Martín, Figs. 11-13: known initial position, error and entropy of Bel",
    ),
    Item("M-C1", compute=A.m_c1, config=A.NotebookConfig, n_seeds=20, seconds=25,
         control=Control(config=_chance_detector, n_seeds=10)),
    Item("M-SM", compute=A.m_sm, config=A.NotebookConfig, n_seeds=10, seconds=15),
)
