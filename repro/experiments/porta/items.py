"""Paper P: its reference, its notebook and the registry entry of every item."""

from __future__ import annotations

from repro.registry import Item, Paper

PAPER = Paper(
    letter="P",
    notebook="03_entropy_action_selection",
    short="Porta, Terwijn, Kröse: efficient entropy-based action selection",
    authors="Josep M. Porta, Bas Terwijn, Ben Kröse",
    title="Efficient Entropy-Based Action Selection for Appearance-Based Robot Localization",
    venue="Proceedings of the IEEE International Conference on Robotics and Automation (ICRA)",
    year=2003,
    from_text="authors, title, affiliation (University of Amsterdam)",
)

ITEMS = (
    Item(
        "P-F2",
        figure="P-F2_test_vs_training",
        caption=("Porta, Fig. 2: an image at a test position and the image at the closest training"
                 " point"),
    ),
    Item(
        "P-F3",
        figure="P-F3_error",
        caption=("Porta, Fig. 3: average error (and std) w.r.t. the correct position as new images"
                 " come in"),
    ),
    Item(
        "P-F4",
        figure="P-F4_particles",
        caption=("Porta, Fig. 4: particles around several hypotheses, then around the single "
                 "correct one"),
    ),
    Item(
        "P-C1",
        figure="P-C1_success",
        caption="Porta, text: success ratio after 3 camera movements > 95%",
    ),
    Item(
        "P-C2",
        figure="P-C2_timing",
        caption=("Porta, text: the cost of evaluating all 22 actions, $O(U I^2 J)$ literal and "
                 "$O(U I^2)$ snapped (< 0.2 s on a Pentium IV)"),
    ),
)
