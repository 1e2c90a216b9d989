"""The recorded-summary functions moved out of notebooks 01 and 03, against plain loops."""

import numpy as np
import pandas as pd
import pytest

from repro.experiments import martin as M
from repro.experiments import porta


def test_porta_error_and_success_summaries():
    rng = np.random.default_rng(0)
    rows = [{"policy": p, "test": t, "seed": s, "image": i, "error_cm": float(rng.uniform(0, 90)),
             "success": bool(rng.random() < 0.7)}
            for p in ("entropy", "random") for t in (0, 1) for s in range(5) for i in range(1, 6)]
    df = pd.DataFrame(rows)
    e = porta.error_summary(df)
    img1 = [r["error_cm"] for r in rows if r["image"] == 1]
    assert e["error_img1_cm"] == pytest.approx(sum(img1) / len(img1))
    for p in ("entropy", "random"):
        v = [r["error_cm"] for r in rows if r["image"] == 4 and r["policy"] == p]
        assert e[f"error_img4_cm_{p}"] == pytest.approx(sum(v) / len(v))
        ok = [r["success"] for r in rows if r["image"] == 4 and r["policy"] == p]
        assert porta.success_summary(df)[f"success_{p}"] == pytest.approx(sum(ok) / len(ok))
    assert set(e) == {"error_img1_cm", "error_img4_cm_entropy", "error_img4_cm_random"}


def test_martin_state_change_summary():
    df = pd.DataFrame({"n_stops": [10, 5], "n_correct": [8, 5], "n_same_node": [1, 0],
                       "n_skipped": [1, 0], "accuracy": [0.8, 1.0], "recall": [0.6, 0.5]})
    s = M.state_change_summary(df)
    assert s["accuracy_mean"] == pytest.approx(0.9)
    assert s["accuracy_std"] == pytest.approx(np.std([0.8, 1.0], ddof=1))
    assert s["pooled"] == pytest.approx(13 / 15)
    assert (s["n_seeds"], s["n_stops"], s["n_same_node"], s["n_skipped"]) == (2, 15, 1, 1)
    assert s["recall_mean"] == pytest.approx(0.55)
