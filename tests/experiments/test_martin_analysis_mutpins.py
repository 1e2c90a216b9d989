"""M-F2's node counts and the notebook's action model pinned where their defaults hide them:
a map without corridors, junctions or rooms counts 0 of each, and a filter whose Table 1
forward outcomes are not the paper's builds its action model from them."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace as NS

import numpy as np

import repro.experiments.martin.analysis as MA
from repro.estimation.markov import build_action_model


def test_m_f2_counts_a_kind_the_map_lacks_as_zero(monkeypatch):
    tm = NS(nodes=[], n_nodes=0, n_states=0)
    monkeypatch.setattr(MA, "office", lambda c: (None, tm))
    monkeypatch.setattr(MA, "side_probes", lambda c: {"n_probes": 7, "n_agree": 6})
    assert MA.m_f2(MA.NotebookConfig()) == {
        "n_nodes": 0, "n_states": 0, "n_corridor": 0, "n_junction": 0, "n_room": 0,
        "n_probes": 7, "n_agree": 6}


def test_m_f2_counts_the_kinds_of_the_office():
    got = MA.m_f2(MA.NotebookConfig())
    # corridor A: 13 nodes, corridor B: 5, one junction, 11 rooms (see the office's spec)
    assert (got["n_corridor"], got["n_junction"], got["n_room"]) == (18, 1, 11)
    assert got["n_nodes"] == 30 and got["n_states"] == 120
    assert got["n_probes"] == 180 == got["n_agree"]


def test_the_action_model_uses_the_filters_forward_outcomes():
    c = MA.NotebookConfig()
    fwd = (0.1, 0.7, 0.1, 0.1)
    c = replace(c, martin=replace(c.martin, forward_probs=fwd))
    _, tm = MA.office(c)
    got = MA.action_model(c)
    want = build_action_model(tm.neighbors, c.martin.turn_probs, fwd)
    assert set(got) == set(want)
    for a in want:
        assert np.array_equal(got[a].toarray(), want[a].toarray()), a
    assert not np.array_equal(got["F"].toarray(),
                              build_action_model(tm.neighbors, c.martin.turn_probs)["F"]
                              .toarray())
