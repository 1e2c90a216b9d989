"""The robustness figure (repro.plotting.robustness): a verdict grid legible at column width."""

import json

import matplotlib.pyplot as plt
import pytest

from repro.paths import ROOT
from repro.plotting import robustness as R
from repro.plotting.common import COLUMN_INCHES, MIN_FONT_PX, smallest_font_px


def record():
    v = {"A-C1": {"verdict": "partly"}, "A-F2": {"verdict": "reproduced"}}
    return {
        "letter": "A", "items": ["A-C1", "A-F2"],
        "parts": [{"name": "runs", "n_seeds": 4}],
        "choices": [{"name": "k", "values": [1, 2, 3], "ours": 2},
                    {"name": "sigma", "values": [0.5, 1.0], "ours": 1.0}],
        "settings": [
            {"kind": "ours", "changes": {}, "verdicts": v},
            {"kind": "one", "changes": {"k": 1},
             "verdicts": {"A-C1": {"verdict": "not reproduced"},
                          "A-F2": {"verdict": "reproduced", "effective": False}}},
            {"kind": "one", "changes": {"k": 3}, "verdicts": v},
            {"kind": "joint", "changes": {"k": 3, "sigma": 0.5}, "verdicts": v},
        ]}


def test_rows_follow_the_choices_with_ours_marked_and_missing_settings_kept():
    rows = R.setting_rows(record())
    assert [(g, label, ours) for g, label, _, ours in rows] == [
        ("k", "1", False), ("k", "2 (ours)", True), ("k", "3", False),
        ("sigma", "0.5", False), ("sigma", "1 (ours)", True),
        ("random joint draws", "draw 1 (2 changed)", False)]
    assert rows[3][2] is None  # sigma = 0.5 alone was not run


def test_cells_say_the_verdict_not_used_and_not_run():
    fig = R.plot_robustness(record())
    words = [t.get_text() for t in fig.axes[0].texts]
    assert words.count("not used") == 1 and words.count("not run") == 2
    assert "not reproduced" in words and "A-C1" in words and "2 (ours)" in words
    plt.close(fig)


@pytest.mark.parametrize("letter", ["M", "P"])
def test_stored_studies_draw_legibly_at_column_width(letter):
    path = ROOT / "results" / "robustness" / f"{letter}.json"
    if not path.is_file():
        pytest.skip(f"no {path}")
    fig = R.plot_robustness(json.loads(path.read_text()))
    assert fig.get_size_inches()[0] <= COLUMN_INCHES + 1.5
    assert smallest_font_px(fig) >= MIN_FONT_PX
    plt.close(fig)
