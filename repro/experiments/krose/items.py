"""Paper K: its reference, its notebook and the registry entry of every item."""

from __future__ import annotations

from repro.registry import Item, Paper

PAPER = Paper(
    letter="K",
    notebook="02_omnidirectional_appearance",
    short="Kröse, Vlassis, Bunschoten: omnidirectional vision for appearance-based localization",
    authors="Ben J. A. Kröse, Nikos Vlassis, Roland Bunschoten",
    title="Omnidirectional Vision for Appearance-Based Robot Localization",
    venue=("In G. D. Hager, H. I. Christensen, H. Bunke, R. Klein (eds.), Sensor Based Intelligent"
           " Robots, Lecture Notes in Computer Science 2238, Springer, pp. 39-50"),
    year=2002,
    from_text="authors, title, volume, pages and year (the text's page header)",
)

ITEMS = (
    Item(
        "K-F1",
        figure="K-F1_eigenimages",
        caption="Kröse, section 3: eigenimages of the panoramic training set and the variance kept",
    ),
    Item(
        "K-F2",
        figure="K-F2_risk_vs_q",
        caption=("Kröse, section 5: expected localization error against the number of features, "
                 "PCA vs supervised"),
    ),
    Item(
        "K-F3",
        figure="K-F3_kernel_width",
        caption="Kröse, section 5: the effect of the kernel width $h$",
    ),
    Item("K-M1"),
    Item("K-M2"),
    Item(
        "K-C1",
        figure="K-C1_supervised_vs_pca",
        caption="Kröse, abstract: the supervised projection localizes better than PCA",
    ),
)
