"""Numbers in the paper notebooks' prose are rendered from recorded results (repro.prose.say),
not typed by hand: a markdown cell may not contain a number that equals a recorded result."""

import re

import pytest

from repro import prose, registry
from repro.paths import REPO_RESULTS, ROOT
from repro.rules import load_rules

#: notebooks whose prose has been moved to rendered numbers (every paper notebook, in the end)
CHECKED: tuple[str, ...] = ("M", "K", "P", "T", "H")
#: per paper, numbers of its configuration that its results also record (seed counts, grid
#: spacings, thresholds): typing them is stating the set-up, not quoting a result
CONFIG_NUMBERS: dict[str, set[str]] = {
    # office geometry (30 m x 2 m corridor, 10 m branch, 11 doors, 12 m repeat, 13 node
    # boundaries, 1.5 m probe range), simulation (0.5 m into a node, 10 deg blue zone, 20%
    # doors open, 0.25 m/s, 120 x 90 camera at 0.3 m), detectors (0.4 face-on aspect, 30%
    # door colour), sensor model (10 renders per state, doors open with p 0.2), seeds and
    # steps (20 seeds, steps 20-40), rule thresholds (80%, 10 and 20 points, entropy 0.5,
    # 50%-100%, 1e-12) and the slipping robot's table (0.25, 0.30, 0.50)
    "M": {"30", "10", "11", "12", "13", "1.5", "0.5", "20%", "0.25", "120", "0.3", "0.4",
          "30%", "80%", "0.2", "20", "50%", "100%", "0.30", "0.50"},
    # K: grid spacing 0.5 m (and its square), clearance 0.35 m, test step 0.4 m, Markov cell
    # 0.1 m, K = 30 components, q up to 10, the h rule's 1%, the rules' 10% and 80%
    "K": {"0.5", "0.25", "0.35", "0.4", "0.1", "30", "10", "1%", "10%", "80%"},
    # P: reference numbers [11], [13]; the paper's 15 deg pan step; the room (7.5 m), image
    # (64 x 48) and camera (1.0 m); phi's width 0.375 m, the trigger 0.02 m² (14 cm), the test
    # poses' 23 cm offset, 100 runs (50 for the ablations), the 0-30 cm sweep; the rules'
    # thresholds (1.2, 0.5, 50%); P-C2's 50 ms target
    "P": {"11", "13", "15", "7.5", "64", "48", "1.0", "0.375", "0.02", "14", "23", "100",
          "50", "30", "1.2", "0.5", "50%"},
    # T: beam spacing 0.5 deg; split 0.3 m; p < 0.05, 90 % and 95 % of the rules; the 46 x 26 m
    # station, 40 and 500 pedestrians, 15 Hz world steps, 1.2 m track width, 0.5 m CLEAR-MOT
    # distance, 0.2 m arc offset; 150 objects of the dense solver; 0.7 / 1.5 m placement and 90
    # cycles at scale; 0.45 / 0.35 m radii, 0.6 m/s guide, 0.8 1/s gain, 0.1 m/s approach;
    # 1.5 x 1.2 m area, 0.3 m/s, 0.9 m blocker; the shift scene's 0.85 m spacing, 0.97 m radius;
    # the rules' 80 %
    "T": {"0.5", "0.3", "0.05", "80", "90", "95", "46", "26", "40", "15", "1.2", "0.2", "150",
          "500", "0.7", "1.5", "0.45", "0.6", "0.8", "0.35", "0.1", "0.9", "0.85", "0.97"},
    # H: the camera's eye height, the map's point counts, the lost threshold and seed count,
    # the object and its 180-pose approach, the WPG's horizon and timing, the gains, time
    # limits and rule thresholds, the swept ranges, PTAM's found-to-attempted loss ratio
    # (0.13) and the preview controller's look-ahead (1.6 s)
    "H": {"0.13", "1.6", "0.50", "60", "20", "180", "0.3", "0.6", "230", "2.00", "0.21",
          "0.2", "90%", "80%",
          "16", "0.8", "300", "20%", "1.0", "3.0", "25%", "75%",
          "21"},  # the issue number the reconstruction changes cite
}


def markdown_cells(py: str) -> list[str]:
    """The markdown cells of a py:percent notebook, as text."""
    cells, cur = [], None
    for line in py.splitlines():
        if line.startswith("# %%"):
            if cur is not None:
                cells.append("\n".join(cur))
            cur = [] if "[markdown]" in line else None
        elif cur is not None:
            cur.append(line[2:] if line.startswith("# ") else line.lstrip("#"))
    if cur is not None:
        cells.append("\n".join(cur))
    return cells


def paper_numbers(letter: str) -> set[str]:
    """Numbers the paper itself prints (the rules' paper and claim fields)."""
    out = set()
    for rule in load_rules(letter).values():
        for f in ("paper", "claim"):
            out.update(re.findall(r"\d+(?:\.\d+)?%?", rule.get(f, "")))
    return out


def typed(letter: str) -> list[tuple[int, str]]:
    p = registry.paper(letter)
    py = (ROOT / "notebooks" / f"{p.notebook}.py").read_text(encoding="utf-8")
    values = prose.recorded_values(sorted(REPO_RESULTS.glob(f"{letter}-*.json")))
    exempt = paper_numbers(letter) | CONFIG_NUMBERS.get(letter, set())
    return [(i, tok) for i, cell in enumerate(markdown_cells(py))
            for tok in prose.typed_numbers(cell, values, exempt)]


@pytest.mark.parametrize("letter", CHECKED)
def test_no_recorded_number_is_typed_in_prose(letter):
    found = typed(letter)
    assert not found, (f"notebook {registry.paper(letter).notebook}: numbers typed in markdown "
                       f"that are recorded results (render them with repro.prose.say): {found}")


def test_the_detector_finds_typed_results_and_spares_the_rest():
    values = [0.305, 44.31, 1073.0, 3.0]
    md = "success 30.5% (or 0.305); error 44 cm, after 3 images; $x = 44$ and `44`; 2016; 1073"
    assert prose.typed_numbers(md, values, exempt={"1073"}) == ["30.5%", "0.305", "44"]


def test_say_renders_from_results():
    assert prose.text("{a:.1f} and {b}", {"a": 1.25}, {"b": "x"}) == "1.2 and x"
