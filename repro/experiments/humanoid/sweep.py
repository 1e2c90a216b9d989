"""The robustness study's settings as numbers for the notebook and the H-C1/H-F7 causes.

``results/robustness/H.json`` (``make robustness``) holds, for every setting of the open
choices, the verdicts of H-F1, H-F7 and H-C1 and the H-C1 and H-F7 counts (``Studied.keep``).
:func:`sweep_summary` turns it into the names the rules of H-C1 and H-F7 read as their
deciding experiment (recorded by notebook 05 as ``results/H-sweep.json``); :func:`setting_rows`
into one row per setting for the figure.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

#: a setting against the paper: Table 1's printed goodness follows only when eq 7 rewards
#: eccentricity, so penalising it is not a reading of the paper
AGAINST_PAPER = {"eccentricity": "penalise"}


def load_study(letter: str = "H") -> dict:
    """The stored robustness record (``robustness/<letter>.json``), searched in the output
    directory first, then in the repository's ``results/`` (``make robustness`` writes it;
    a notebook executed with ``REPRO_OUTPUT_DIR`` reads the committed one)."""
    from repro.paths import results_search_path

    for d in results_search_path():
        p = Path(d) / "robustness" / f"{letter}.json"
        if p.exists():
            return json.loads(p.read_text())
    raise FileNotFoundError(f"no robustness/{letter}.json in {results_search_path()}; run "
                            f"python -m repro.robustness {letter}")


def shown(row: dict) -> str:
    """A setting as text: "ours", or its changed choices in display units."""
    return ", ".join(f"{k} {v}" for k, v in row.get("shown", row["changes"]).items()) or "ours"


def consistent(row: dict) -> bool:
    """Whether a setting reads the paper as printed (no choice of :data:`AGAINST_PAPER`)."""
    return not any(row["changes"].get(k) == v for k, v in AGAINST_PAPER.items())


def sweep_summary(rec: dict) -> dict:
    """The deciding experiment of H-C1 and H-F7: in how many settings consistent with the
    paper each is reproduced (and which), and its verdict with eccentricity penalised."""
    rows = rec["settings"]
    seeds = {p["name"]: p["n_seeds"] for p in rec["parts"]}
    out = {"sweep_n_settings": sum(r["verdicts"]["H-C1"].get("effective", True) for r in rows),
           "sweep_c1_seeds": seeds.get("H-C1", 0)}
    for item, key in (("H-C1", "c1"), ("H-F7", "f7")):
        eff = [r for r in rows if r["verdicts"][item].get("effective", True)]
        ok = [r for r in eff if consistent(r) and r["verdicts"][item]["verdict"] == "reproduced"]
        out[f"{key}_open_reproduced"] = len(ok)
        out[f"{key}_open_list"] = "; ".join(shown(r) for r in ok) or "none"
        pen = [r for r in eff if r["kind"] == "one" and not consistent(r)]
        out[f"{key}_penalise_verdict"] = pen[0]["verdicts"][item]["verdict"] if pen else "not run"
    # the reach target's settings, for the isotropy section: losses and what preceded them
    ours = {c["name"]: c["ours"] for c in rec.get("choices", [])}
    for r in rows:
        if "target_wall_m" not in ours:
            break
        if r["kind"] == "ours" or (r["kind"] == "one" and "target_wall_m" in r["changes"]):
            d = r["changes"].get("target_wall_m", ours["target_wall_m"])
            vals = r["verdicts"]["H-C1"].get("values", {})
            tag = f"t{round(10 * d)}"
            for k in TARGET_KEYS:
                out[f"{tag}_{k}"] = vals.get(k, float("nan"))
    return out


#: H-C1 values the summary keeps for each reach-target setting
TARGET_KEYS = ("pers_reach", "cent_lost_reach", "pers_lost_reach", "loss_winner_reach",
               "loss_flip_reach", "loss_leaving_reach", "flip_iso_reach", "jump_iso_reach",
               "iso_step_frac_reach")


def setting_rows(rec: dict, item: str = "H-C1") -> pd.DataFrame:
    """One row per setting of the study: kind, the choice changed (one at a time) and its
    shown value, the verdict of ``item`` and its stored values."""
    out = []
    for r in rec["settings"]:
        v = r["verdicts"][item]
        name, value = (next(iter(r.get("shown", r["changes"]).items())) if r["kind"] == "one"
                       else ("", shown(r)))
        out.append({"kind": r["kind"], "choice": name, "value": value, "verdict": v["verdict"],
                    "effective": v.get("effective", True), **v.get("values", {})})
    return pd.DataFrame(out)
