"""The reproduction table's robustness column, from ``results/robustness/<L>.json``.

Every row gets an entry (:func:`robustness_text`): "holds in 7 of 9 settings; flips to
partly when n_people = 60" for a claim a study recomputed ("holds": the verdict is the one at
our setting; when the study's smaller seed count changes that verdict from the table's, the
entry starts by saying so); "n/a: ..." for a rule whose verdict is n/a (by
construction, a method check, a configuration sanity check: there is no verdict to vary);
"not studied: <why>" for a result no study recomputes (:data:`NOT_STUDIED`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from repro.paths import results_dir

#: results without a robustness study, and why (shown in the column as "not studied: ...")
NOT_STUDIED = {
    "P-F2": "a deterministic comparison of noise-free renders; none of the varied choices "
            "enters it, and its own (the 64 x 48 image size) needs a new training set",
    "P-C2": "timing exponents of the entropy computation, set by the machine and the "
            "algorithm, not by the open choices",
    "T-A1": "its open choices are the obstruction detector's thresholds and area "
            "(KlugeConfig.obstruction), which the study does not vary, to stay within its "
            "time budget",
    "H-F2": "deterministic geometry of the map and the views (no seeded draw)",
    "H-F3": "deterministic geometry of the map and the views (no seeded draw)",
    "H-T1-sim": "deterministic geometry of the map and the views (no seeded draw)",
    "H-F4": "deterministic geometry of the map and the views (no seeded draw)",
}


def robustness_path(letter: str, directory: Path | None = None) -> Path:
    return (results_dir() if directory is None else Path(directory)) / "robustness" / \
        f"{letter}.json"


def _fmt(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def summarise_item(rec: dict, item: str) -> dict | None:
    """Our verdict of ``item``, the effective settings (those that change what the item
    computes; ours counts) where it holds, where it flips, and how many settings changed only
    choices the item does not read (``n_unused``)."""
    rows = [r for r in rec["settings"] if item in r["verdicts"]]
    ours = [r for r in rows if r["kind"] == "ours"]
    if not ours:
        return None
    v0 = ours[0]["verdicts"][item]["verdict"]
    eff = [r for r in rows if r["verdicts"][item].get("effective", True)]
    flips = [r for r in eff if r["verdicts"][item]["verdict"] != v0]
    return {"verdict": v0, "n": len(eff), "n_same": len(eff) - len(flips), "flips": flips,
            "n_unused": len(rows) - len(eff)}


def _rule(item: str) -> dict | None:
    from repro.claims import load_rules

    letter = item.split("-", 1)[0]
    return load_rules(letter).get(item) if letter.isalpha() else None


def _table_verdict(item: str, rule: dict) -> str | None:
    """The table's verdict of ``item``, rendered from the recorded results (None if they
    are missing)."""
    from repro.claims import ClaimRuleError, render_row

    try:
        return render_row(item, rule)["verdict"]
    except ClaimRuleError:
        return None


def robustness_text(item: str, directory: Path | None = None) -> str | None:
    """The robustness column of ``item`` (see the module doc); None for an item without a
    claim rule."""
    from repro.claims import NA_LABEL

    rule = _rule(item)
    if rule is None:
        return None
    if rule["kind"] != "result":
        return f"n/a: {NA_LABEL[rule['kind']]}, no verdict to vary"
    path = robustness_path(item.split("-", 1)[0], directory)
    s = summarise_item(json.loads(path.read_text()), item) if path.exists() else None
    if s is None:
        why = NOT_STUDIED.get(item)
        return f"not studied: {why}" if why else "not studied"
    text = f"holds in {s['n_same']} of {s['n']} effective settings"
    if s["n_unused"]:
        text += f" ({s['n_unused']} not used by this claim)"
    table = _table_verdict(item, rule)
    if table is not None and table != s["verdict"]:
        text = f"our setting gives {s['verdict']} with the study's seeds (table: {table}); " + text
    if not s["flips"]:
        return text
    by_verdict: dict[str, list[str]] = {}
    for r in s["flips"]:
        shown = r.get("shown", {})
        when = " and ".join(f"{k} = {shown.get(k, _fmt(v))}" for k, v in r["changes"].items())
        by_verdict.setdefault(r["verdicts"][item]["verdict"], []).append(when)
    parts = []
    for verdict, whens in by_verdict.items():
        shown = whens if len(whens) <= 3 else [*whens[:2], f"{len(whens) - 2} more settings"]
        parts.append(f"{verdict} when {' or '.join(shown)}")
    return text + "; flips to " + "; to ".join(parts)
