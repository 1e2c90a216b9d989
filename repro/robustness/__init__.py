"""Robustness of the verdicts: would they change had we chosen differently where a paper is silent?

For each paper a study (:mod:`repro.robustness.studies`) names the claims it recomputes, the
trials and analyses the notebook uses for them, and the **open choices**: config fields the
notebook states as "Reconstruction:" or "our choice", each with a few values around ours.
:func:`run_study` (:mod:`repro.robustness.core`) runs our setting, each other value one at a
time and a small seeded random joint sample, and recomputes each verdict with the
reproduction table's own rules. The outcome goes to ``results/robustness/<LETTER>.json``;
:func:`robustness_text` (:mod:`repro.robustness.report`) turns it into the table's robustness
column, with an entry for every row ("holds in 7 of 9 settings; flips to partly when
n_people = 60", "n/a: method check, no verdict to vary", "not studied: <why>").

Trials run through :func:`repro.runner.run_trials`, so ``REPRO_SCHEDULER`` sends them to
Dask; ``REPRO_SCALE`` multiplies the seed counts. ``python -m repro.robustness [LETTER ...]``
(``make robustness``) runs the studies and draws ``figures/<L>-robustness.png``.
"""

from repro.robustness.core import (
    VERDICT_ORDER,
    Choice,
    Part,
    Study,
    get_field,
    run_part,
    run_study,
    settings,
    verdict,
    verdicts,
    with_changes,
    with_field,
)
from repro.robustness.report import NOT_STUDIED, robustness_path, robustness_text, summarise_item
from repro.robustness.studies import STUDIES

__all__ = ["VERDICT_ORDER", "Choice", "Part", "Study", "get_field", "run_part", "run_study",
           "settings", "verdict", "verdicts", "with_changes", "with_field", "NOT_STUDIED",
           "robustness_path", "robustness_text", "summarise_item", "STUDIES", "main"]


def main(argv: list[str] | None = None) -> int:
    from repro.robustness.__main__ import main as _main

    return _main(argv)
