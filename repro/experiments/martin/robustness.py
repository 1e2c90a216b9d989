"""What notebook 01 reads from its robustness study (``results/robustness/M.json``, written by
``make robustness``; :mod:`repro.robustness.studies.martin`): M-C1's accuracy over the free
parameters, and the value kept at one setting (for the exercises)."""

from __future__ import annotations

import json

import numpy as np

from repro.paths import results_search_path

#: how the robustness study's choices read in a row (M-C1)
CHOICE_LABELS = {"martin.n_people": "walkers", "martin.p_door_open": "open doors",
                 "martin.debounce": "debounce", "alpha": "smoothing"}


def robustness_record(letter: str = "M") -> dict:
    """The stored robustness study (``results/robustness/<letter>.json``, ``make
    robustness``), from the first results directory that has it."""
    for d in results_search_path():
        p = d / "robustness" / f"{letter}.json"
        if p.exists():
            return json.loads(p.read_text(encoding="utf-8"))
    raise FileNotFoundError(f"no results/robustness/{letter}.json: run make robustness")


def setting_value(rec: dict, item: str, name: str, changes: dict) -> float:
    """The value ``name`` the robustness record ``rec`` kept for ``item`` at the setting
    with exactly ``changes`` (ours where a change is our own value)."""
    base = {c["name"]: c["ours"] for c in rec["choices"]}
    want = {k: v for k, v in changes.items() if base.get(k) != v}
    for r in rec["settings"]:
        if r["changes"] == want and "values" in r["verdicts"].get(item, {}):
            return r["verdicts"][item]["values"][name]
    raise ValueError(f"the robustness record keeps no {item} {name} at {changes}")


def c1_range(rec: dict) -> dict:
    """M-C1 over the free parameters: the range of the mean accuracy over the effective
    settings of the robustness record ``rec`` (each at the study's seed count), with the
    setting of the lowest and the highest."""
    rows = [r for r in rec["settings"] if "M-C1" in r["verdicts"]
            and r["verdicts"]["M-C1"].get("effective", True)]
    if not rows or any("values" not in r["verdicts"]["M-C1"] for r in rows):
        raise ValueError("the robustness record keeps no M-C1 accuracy: run make robustness")
    acc = [r["verdicts"]["M-C1"]["values"]["accuracy_mean"] for r in rows]

    def at(r):
        return ", ".join(f"{CHOICE_LABELS.get(k, k)} {v}" for k, v in
                         r.get("shown", r["changes"]).items()) or "our setting"

    lo, hi = int(np.argmin(acc)), int(np.argmax(acc))
    return {"acc_min": acc[lo], "acc_min_at": at(rows[lo]), "acc_max": acc[hi],
            "acc_max_at": at(rows[hi]), "n_settings": len(rows),
            "study_seeds": next(p["n_seeds"] for p in rec["parts"] if p["name"] == "M-C1")}
