"""``python -m repro.robustness [LETTER ...]``: run the robustness studies (all by default).

The serial studies (in one process, keeping their experiment's model caches) run one after
the other in a child process beside the others, whose trials use the worker pool (or the
``REPRO_SCHEDULER``), so that both cores stay busy; ``--here`` runs the given studies in this
process. Prints each claim's robustness text and the seconds of each study and part.
"""

from __future__ import annotations

import subprocess
import sys
import time


def main(argv: list[str] | None = None) -> int:
    from repro.plotting.common import savefig
    from repro.plotting.robustness import plot_robustness
    from repro.robustness.core import run_study
    from repro.robustness.report import robustness_text
    from repro.robustness.studies import STUDIES

    args = list(argv if argv is not None else sys.argv[1:])
    here = "--here" in args  # run every study given in this process (the child's call)
    letters = [a for a in args if a != "--here"] or list(STUDIES)
    for L in letters:
        if L not in STUDIES:
            print(f"error: no robustness study {L!r}; available: {', '.join(STUDIES)}",
                  file=sys.stderr)
            return 2
    serial = [] if here else [L for L in letters if STUDIES[L]().serial]
    if len(serial) == len(letters):
        serial = []  # nothing to run beside them
    child = (subprocess.Popen([sys.executable, "-m", "repro.robustness", "--here", *serial])
             if serial else None)
    t0 = time.perf_counter()
    for L in letters:
        if L in serial:
            continue
        study = STUDIES[L]()
        rec = run_study(study)
        savefig(plot_robustness(rec), f"{L}-robustness", dpi=150)
        for item in study.items:
            print(f"{item}: {robustness_text(item)}")
        print(f"{L}: {rec['seconds']:.0f} s ("
              + ", ".join(f"{p['name']} {p['n_seeds']} seeds {p['seconds']:.0f} s"
                          for p in rec["parts"]) + ")", flush=True)
    rc = child.wait() if child else 0
    if len(letters) > 1:
        print(f"robustness: {time.perf_counter() - t0:.0f} s wall", flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
