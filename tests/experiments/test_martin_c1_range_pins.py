"""c1_range (M-C1 over the free parameters) pinned on a hand-made robustness record: the
effective settings only (a setting without the flag counts as effective), the lowest and
highest accuracy with their settings in display labels (two changes joined by ', '), the
refusal word for word, and the study's seed count."""

from __future__ import annotations

import pytest

from repro.experiments.martin import robustness as MR


def _row(kind, shown, acc, effective=None):
    v = {"verdict": "partly", "values": {"accuracy_mean": acc}}
    if effective is not None:
        v["effective"] = effective
    return {"kind": kind, "changes": dict(shown), "shown": dict(shown), "verdicts": {"M-C1": v}}


def test_the_range_over_the_effective_settings():
    label = next(iter(MR.CHOICE_LABELS))
    rec = {"parts": [{"name": "M-F7", "n_seeds": 3}, {"name": "M-C1", "n_seeds": 10}],
           "settings": [_row("ours", {}, 0.8),
                        _row("one", {"zz": "b"}, 0.95, effective=False),  # not counted
                        _row("joint", {label: "x", "zz": "y"}, 0.6),
                        _row("one", {"zz": "c"}, 0.9, effective=True)]}
    got = MR.c1_range(rec)
    assert got == {"acc_min": 0.6, "acc_min_at": f"{MR.CHOICE_LABELS[label]} x, zz y",
                   "acc_max": 0.9, "acc_max_at": "zz c", "n_settings": 3, "study_seeds": 10}
    rec["settings"] = rec["settings"][:1]
    assert MR.c1_range(rec)["acc_min_at"] == "our setting"


def test_a_record_without_accuracies_is_refused():
    rec = {"parts": [{"name": "M-C1", "n_seeds": 10}],
           "settings": [{"kind": "ours", "changes": {}, "verdicts": {"M-C1": {"verdict": "x"}}}]}
    with pytest.raises(ValueError) as e:
        MR.c1_range(rec)
    assert str(e.value) == "the robustness record keeps no M-C1 accuracy: run make robustness"
