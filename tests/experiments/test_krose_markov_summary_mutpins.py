"""K-M2's summary over the whole run, from a fake error table: the ``markov_all_*`` numbers
are the median over seeds of each run's mean error over all its steps."""

from __future__ import annotations

import numpy as np
import pandas as pd

from repro.experiments.krose.analysis import markov_summary


def test_markov_all_is_the_median_of_the_whole_run_means():
    rows = []
    for seed in (1, 2, 3):
        for method, base in (("pca", 1.0), ("supervised", 2.0), ("none", 5.0)):
            for step in range(4):
                rows.append({"seed": seed, "method": method, "step": step,
                             "error_m": base * seed + step})
    out = markov_summary(pd.DataFrame(rows))
    # each run's mean over steps 0..3 is base * seed + 1.5; the median over seeds 1..3 is seed 2
    assert out["markov_all_pca"] == 3.5
    assert out["markov_all_sup"] == 5.5
    assert out["markov_all_none"] == 11.5
    assert np.isclose(out["markov_err_pca"], 4.5)  # second half: steps 2, 3 of seed 2
