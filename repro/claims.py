"""The reproduction table, computed: every row rendered from a stated rule and recorded results.

Each paper's reference file ``data/reference/<L>.json`` carries, next to its accepted values,
a top-level ``"_claims"`` object with one rule per item, written before the run
(:mod:`repro.rules` holds the expression language and the loader)::

    "M-C1": {
      "claim": "state-change detection accuracy",
      "paper": "82%",
      "kind": "result",
      "reads": ["M-C1"],
      "criterion": "|ours - 82%| <= 10 points; partly: <= 20 points",
      "reproduced": "abs(accuracy_mean - 0.82) <= 0.10",
      "partly": "abs(accuracy_mean - 0.82) <= 0.20",
      "ours": "{accuracy_mean:.0%} ({n_seeds} seeds)",
      "explanation": "{'above' if accuracy_mean > 0.82 else 'below'} the paper's value",
      "control": "a detector that stops at the same rate at random",
      "cause": {"ours": "...", "paper": "...", "why": "deciding experiment: ... {x:.2f}"}
    }

``kind`` is ``"result"`` for a claim the paper makes about the world (the verdict is
``reproduced`` when the first expression holds, else ``partly`` when the second holds, else
``not reproduced``) or one of :data:`repro.rules.NA_KINDS` for a value that follows from our
own configuration (verdict ``n/a``; an optional ``"holds"`` expression must be true, or the row
refuses to render). ``reads`` names the items whose ``results/<ITEM>.json`` (written by
:func:`repro.reference.record`) supply the names used by the expressions; it defaults to the
item itself. ``rule_changed``, if present, says what a rule was before it was changed after
seeing results; it is appended to the explanation.

Two columns say how far a verdict can be trusted:

- **control**: ``control`` names a negative control, a plausible wrong reconstruction or a
  null method computed by the item's own function with another config
  (:class:`repro.registry.Control`) and recorded as ``results/control/<ITEM>.json``
  (:func:`repro.reference.record_control`). The same rule is evaluated on it: "rejected" when
  the control gets a lower verdict than ours, "passes too" otherwise (then the rule cannot
  tell our reconstruction from the wrong one), "fails too" when both are not reproduced.
- **cause**: for a row that is partly or not reproduced, ``cause`` says whose failure it is:
  "ours" when its ``ours`` expression holds (a deciding experiment shows our reconstruction is
  the reason), else "paper" when its ``paper`` expression holds (the claim fails under the
  paper's stated conditions and every reconstruction we tried), else "undecided"; ``why`` is a
  template naming the deciding experiment and quoting its number.

Pre-registration: :func:`repro.reference.record` stores the hash of an item's rule
(:func:`repro.rules.rule_hash`) with its results; :func:`verify_table` fails when the rule's
verdict fields changed since, unless ``rule_changed`` says what it was.

The stored table ``data/reference/claims.csv`` is what notebooks write via
:func:`write_claims`; ``tests/test_claims.py`` re-renders every row from ``results/`` and the
rules and fails on any row that does not follow (a typed-in or stale row).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from repro.paths import REFERENCE_DIR, claims_file, results_search_path
from repro.registry import item_order
from repro.rules import (  # noqa: F401  (re-exported: the engine's public names)
    CAUSES,
    FUNCTIONS,
    KINDS,
    NA_KINDS,
    NA_LABEL,
    RULE_FIELDS,
    ClaimRuleError,
    cause_of,
    evaluate,
    load_rules,
    render,
    rule_hash,
    truth,
)

CLAIMS_FILE = REFERENCE_DIR / "claims.csv"
CLAIM_COLUMNS = ["item", "claim", "paper", "ours", "criterion", "verdict", "control", "cause",
                 "explanation"]
VERDICTS = ("reproduced", "partly", "not reproduced", "n/a")
VERDICT_RANK = {"not reproduced": 0, "partly": 1, "reproduced": 2}
#: the results key under which :func:`repro.reference.record` stores the rule's hash
RULE_KEY = "_rules"
CONTROL_DIR = "control"  # results/control/<ITEM>.json

LEGEND = {
    "reproduced": "our result meets the rule stated for the paper's claim",
    "partly": "it meets the weaker rule only (part of the claim holds, or holds less strongly)",
    "not reproduced": "it meets neither rule",
    "n/a": "not a claim about the world: the value follows from our own configuration "
           "(by construction, a method check or a configuration sanity check)",
}
COLUMN_LEGEND = (
    "**control**: the rule evaluated on a negative control (a plausible wrong reconstruction "
    "or a null method run by the same trial code): *rejected* when the control gets a lower "
    "verdict than ours, *passes too* when the rule cannot tell them apart (*fails too* when "
    "both are not reproduced). **cause**: for a "
    "row that is partly or not reproduced, whose failure it is: *paper* (the claim fails under "
    "the paper's conditions and every reconstruction we tried), *ours* (a deciding experiment "
    "shows our reconstruction is the reason) or *undecided*, with the deciding experiment")


# --------------------------------------------------------------------------- results

def _load_result_file(path: Path, item: str) -> dict:
    """The results object in ``path`` (:func:`repro.datafiles.read_json_object`: one line per
    failure kind, naming the file and the item)."""
    from repro.datafiles import read_json_object

    try:
        return read_json_object(path, "results file", ClaimRuleError)
    except ClaimRuleError as exc:
        raise ClaimRuleError(f"{item}: its results {exc}") from None


def _find(item: str, search: list[Path], sub: str = "") -> Path | None:
    from repro.reference import result_path

    for d in search:
        p = result_path(item, Path(d) / sub if sub else d)
        if p.exists():
            return p
    return None


def read_results(items: list[str], search: list[Path] | None = None) -> dict[str, Any]:
    """The recorded results of ``items``, merged into one namespace (keys must not collide;
    the rule hash each file carries is left out)."""
    from repro.reference import result_path

    search = results_search_path() if search is None else search
    names: dict[str, Any] = {}
    for item in items:
        p = _find(item, search)
        if p is None:
            raise ClaimRuleError(f"{item}: no recorded results ({result_path(item, search[0])})")
        data = _load_result_file(p, item)
        data.pop(RULE_KEY, None)
        clash = set(data) & set(names)
        if clash:
            raise ClaimRuleError(f"{item}: result keys {sorted(clash)} also in another file "
                                 "this rule reads")
        names.update(data)
    return names


def recorded_rule_hash(item: str, rule: dict, search: list[Path] | None = None) -> str | None:
    """The hash of ``item``'s rule stored with the first results file it reads (None if none
    was stored)."""
    first = rule.get("reads", [item])[0]
    p = _find(first, results_search_path() if search is None else search)
    stamps = {} if p is None else _load_result_file(p, first).get(RULE_KEY) or {}
    return stamps.get(item) if isinstance(stamps, dict) else None


def read_control(item: str, rule: dict, search: list[Path] | None = None) -> dict | None:
    """The names the rule reads with ``item``'s own results replaced by its negative
    control's (``results/control/<ITEM>.json``); None when no control was recorded."""
    search = results_search_path() if search is None else search
    p = _find(item, search, CONTROL_DIR)
    if p is None:
        return None
    names = _load_result_file(p, item)
    names.pop(RULE_KEY, None)
    def file(name: str) -> str:  # "M-F5/F6" and "M-F5_F6" name the same results file
        return name.replace("/", "_")

    others = [i for i in rule.get("reads", [item]) if file(i) != file(item)]
    if others:
        rest = read_results(others, search)
        clash = set(rest) & set(names)
        if clash:
            raise ClaimRuleError(f"{item}: control keys {sorted(clash)} also in another file "
                                 "this rule reads")
        names.update(rest)
    return names


# --------------------------------------------------------------------------- rows

def _field(name: str, fn: Callable, *args: Any) -> Any:
    """``fn(*args)`` with a ClaimRuleError prefixed by the rule field it comes from."""
    try:
        return fn(*args)
    except ClaimRuleError as exc:
        raise ClaimRuleError(f"rule field {name!r}: {exc}") from None


def result_verdict(rule: dict, names: dict) -> str:
    """The verdict of a ``"result"`` rule on ``names``."""
    if _field("reproduced", truth, rule["reproduced"], names):
        return "reproduced"
    return "partly" if _field("partly", truth, rule["partly"], names) else "not reproduced"


def _control_text(item: str, rule: dict, verdict: str, search) -> str:
    if rule["kind"] != "result":
        return ""
    if "control" not in rule:
        return "" if verdict == "not reproduced" else "none stated"
    names = read_control(item, rule, search)
    if names is None:
        return f"not run: {rule['control']}"
    try:
        cv = result_verdict(rule, names)
    except ClaimRuleError as exc:
        raise ClaimRuleError(f"on its negative control: {exc}") from None
    word = ("rejected" if VERDICT_RANK[cv] < VERDICT_RANK[verdict] else
            "fails too" if cv == "not reproduced" else "passes too")
    return f"{word}: {rule['control']} gives {cv}"


def _cause_text(rule: dict, verdict: str, names: dict) -> str:
    if verdict not in ("partly", "not reproduced"):
        return ""
    if "cause" not in rule:
        return "not stated"
    return (f"{_field('cause', cause_of, rule, names)}: "
            f"{_field('cause.why', render, rule['cause']['why'], names)}")


def render_row(item: str, rule: dict, search: list[Path] | None = None) -> dict[str, str]:
    """One row of the reproduction table, computed from ``rule`` and the recorded results."""
    names = read_results(rule.get("reads", [item]), search)
    try:
        if rule["kind"] == "result":
            verdict = result_verdict(rule, names)
        else:
            if "holds" in rule and not _field("holds", truth, rule["holds"], names):
                raise ClaimRuleError(f"its {NA_LABEL[rule['kind']]} "
                                     f"{rule['holds']!r} does not hold")
            verdict = "n/a"
        explanation = _field("explanation", render, rule.get("explanation", ""), names)
        if rule["kind"] != "result":
            label = NA_LABEL[rule["kind"]]
            explanation = f"{label[0].upper()}{label[1:]}" + (f": {explanation}"
                                                              if explanation else ".")
        if rule.get("rule_changed"):
            sep = " " if explanation.endswith(".") else (". " if explanation else "")
            explanation += f"{sep}Rule changed after seeing results: {rule['rule_changed']}"
        row = dict(item=item, claim=rule["claim"], paper=rule["paper"],
                   ours=_field("ours", render, rule["ours"], names),
                   criterion=_field("criterion", render, rule["criterion"], names),
                   verdict=verdict, control=_control_text(item, rule, verdict, search),
                   cause=_cause_text(rule, verdict, names), explanation=explanation)
    except ClaimRuleError as exc:
        raise ClaimRuleError(f"{item}: {exc}") from None
    except (TypeError, KeyError, IndexError, ZeroDivisionError, ValueError) as exc:
        raise ClaimRuleError(f"{item}: cannot evaluate its rule on the recorded results: "
                             f"{type(exc).__name__}: {exc}") from None
    assert row["verdict"] in VERDICTS
    return row


def render_rows(letter: str, search: list[Path] | None = None,
                directory: Path = REFERENCE_DIR) -> pd.DataFrame:
    """Every row of paper ``letter``, rendered from its rules and results (paper order)."""
    rules = load_rules(letter, directory)
    rows = [render_row(item, rules[item], search) for item in sorted(rules, key=item_order)]
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


class ClaimRows(pd.DataFrame):
    """Rows of the reproduction table that a notebook shows whole: no pandas ``...`` in long
    cells, no rows or columns left out (in HTML and as text). Selecting columns or rows keeps
    the class, so ``write_claims("T")[["item", "ours", "verdict"]]`` shows whole too."""

    @property
    def _constructor(self):
        return ClaimRows

    def _whole(self):
        return pd.option_context("display.max_colwidth", None, "display.max_rows", None,
                                 "display.max_columns", None, "display.width", None)

    def _repr_html_(self):
        with self._whole():
            return super()._repr_html_()

    def __repr__(self):
        with self._whole():
            return super().__repr__()


def write_claims(letter: str, path: Path | None = None,
                 directory: Path = REFERENCE_DIR) -> pd.DataFrame:
    """Render paper ``letter``'s rows and write them into the reproduction table.

    Returns the rows as :class:`ClaimRows` (a notebook cell ending in ``write_claims("M")``
    shows them whole).
    """
    df = render_rows(letter, directory=directory)
    if df.empty:
        raise ClaimRuleError(f"no claim rules for paper {letter!r} in {REFERENCE_DIR}")
    update_claims(df.to_dict("records"), letter, path)
    return ClaimRows(df[["item", "paper", "ours", "verdict", "control", "cause"]])


def verify_table(path: Path, search: list[Path] | None = None,
                 directory: Path = REFERENCE_DIR) -> list[str]:
    """Differences between the stored table at ``path`` and the rows the rules compute.

    Returns one line per problem: a row without a rule, a rule without a row, a field that
    does not follow from the recorded results, or a rule whose verdict fields changed since
    its results were recorded without a ``rule_changed`` note.
    """
    stored = load_claims(path)
    rules = load_rules(None, directory)
    problems = []
    seen = set()
    for _, r in stored.iterrows():
        item = r["item"]
        if item in seen:
            problems.append(f"{item}: two rows")
        seen.add(item)
        if item not in rules:
            problems.append(f"{item}: row has no rule in data/reference (typed in?)")
            continue
        try:
            want = render_row(item, rules[item], search)
            stamp = recorded_rule_hash(item, rules[item], search)
        except ClaimRuleError as exc:
            problems.append(str(exc))
            continue
        now = rule_hash(rules[item])
        if stamp is None:
            problems.append(f"{item}: its results carry no rule hash (recorded before the "
                            "rule was stamped; re-run its notebook)")
        elif stamp != now and not rules[item].get("rule_changed"):
            problems.append(f"{item}: its rule changed since its results were recorded "
                            f"(hash {stamp} -> {now}) and has no rule_changed note saying "
                            "what it was")
        for c in CLAIM_COLUMNS:
            if str(r[c]) != want[c]:
                problems.append(f"{item}: {c} is {r[c]!r} but the rule gives {want[c]!r}")
    for item in sorted(set(rules) - seen):
        problems.append(f"{item}: rule has no row in the table (notebook not run?)")
    return problems


# --------------------------------------------------------------------------- the stored table

def load_claims(path: Path = CLAIMS_FILE) -> pd.DataFrame:
    """The reproduction table, validated (a table written before the control and cause
    columns existed reads with those columns empty).

    Read by :func:`repro.datafiles.read_csv_rows`: a directory, a file that is not UTF-8, an
    unterminated quote, a ragged row or a missing column is one line naming the file."""
    from repro.datafiles import read_csv_rows
    from repro.reference import ReferenceFileError

    path = Path(path)
    if not path.exists() and not path.is_symlink():
        return pd.DataFrame(columns=CLAIM_COLUMNS)
    rows = read_csv_rows(path, CLAIM_COLUMNS, "reproduction table", ReferenceFileError,
                         optional=("control", "cause"))
    df = pd.DataFrame(rows, columns=CLAIM_COLUMNS, dtype=str)
    bad = df[~df["verdict"].isin(VERDICTS)]
    if len(bad):
        raise ReferenceFileError(f"{path}: item {bad.iloc[0]['item']}: verdict "
                                 f"{bad.iloc[0]['verdict']!r} is not one of {VERDICTS}")
    return df[CLAIM_COLUMNS]


def update_claims(rows: list[dict], letter: str, path: Path | None = None) -> None:
    """Replace the rows of paper ``letter`` in the reproduction table with ``rows``.

    Read-modify-write under an exclusive file lock, written through a temporary file and a
    rename, so notebooks running in parallel neither lose each other's rows nor leave a
    half-written table.
    """
    import fcntl

    path = claims_file() if path is None else Path(path)
    for r in rows:
        if set(r) != set(CLAIM_COLUMNS):
            raise ValueError(f"claim row must have exactly the columns {CLAIM_COLUMNS}, "
                             f"got {sorted(r)}")
        if r["verdict"] not in VERDICTS:
            raise ValueError(f"{r['item']}: verdict {r['verdict']!r} is not one of {VERDICTS}")
        if not str(r["item"]).startswith(f"{letter}-"):
            raise ValueError(f"{r['item']}: not an item of paper {letter!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    lock = path.with_name(f".{path.name}.lock")
    with open(lock, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        old = load_claims(path)
        keep = old[~old["item"].str.startswith(f"{letter}-")]
        new = pd.concat([keep, pd.DataFrame(rows, columns=CLAIM_COLUMNS)], ignore_index=True)
        new = new.iloc[sorted(range(len(new)), key=lambda i: item_order(new.iloc[i]["item"]))]
        tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
        new.to_csv(tmp, index=False)
        os.replace(tmp, path)


# --------------------------------------------------------------------------- the Markdown table

def summary_line(df: pd.DataFrame) -> str:
    """Counts per verdict and, for the rows that fail, per cause, e.g. ``38 rows: 14
    reproduced, 11 partly, 3 not reproduced, 10 n/a; causes of the 14 that fail: 5 paper,
    6 ours, 3 undecided``."""
    counts = df["verdict"].value_counts()
    parts = [f"{int(counts.get(v, 0))} {v}" for v in VERDICTS if counts.get(v, 0)]
    line = f"{len(df)} rows: " + ", ".join(parts)
    failing = df[df["verdict"].isin(["partly", "not reproduced"])]
    if len(failing) and "cause" in df.columns:
        kinds = failing["cause"].str.split(":", n=1).str[0].str.strip()
        ccount = kinds.value_counts()
        cparts = [f"{int(ccount[c])} {c}" for c in (*CAUSES, "not stated") if c in ccount]
        line += f"; causes of the {len(failing)} that fail: " + ", ".join(cparts)
    return line


def _cell(v: Any) -> str:
    return str(v).replace("|", "\\|").replace("\n", " ")


def claims_markdown(path: Path | None = None,
                    robustness: Callable[[str], str | None] | None = None,
                    link: Callable[[str], str | None] | None = None,
                    items: list[str] | None = None) -> str:
    """The reproduction table as Markdown in paper order, with a count line and a legend.

    ``robustness(item)`` gives the robustness column's text (e.g.
    :func:`repro.robustness.robustness_text`; the column is left out when None);
    ``link(item)`` a URL for the item ID (plain text when None); ``items`` restricts the
    rows (the count line then counts those).
    """
    df = load_claims(CLAIMS_FILE if path is None else path)
    if items is not None:
        df = df[df["item"].isin(items)]
    df = df.iloc[sorted(range(len(df)), key=lambda i: item_order(df.iloc[i]["item"]))]
    cols = list(CLAIM_COLUMNS)
    if robustness is not None:
        df = df.assign(robustness=[robustness(i) or ("n/a" if v == "n/a" else "not studied")
                                   for i, v in zip(df["item"], df["verdict"], strict=True)])
        cols.append("robustness")
    legend = "; ".join(f"**{v}**: {LEGEND[v]}" for v in VERDICTS)
    rob = (" **robustness**: how many settings of the choices the paper leaves open give the "
           "same verdict (`make robustness`)." if robustness is not None else "")
    head = (f"{summary_line(df)}.\n\n{legend}. {COLUMN_LEGEND}.{rob}\n\n"
            "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")

    def ident(i: str) -> str:
        url = link(i) if link else None
        return f"[{i}]({url})" if url else i

    body = "".join("| " + " | ".join(ident(r[c]) if c == "item" else _cell(r[c]) for c in cols)
                   + " |\n" for _, r in df.iterrows())
    return head + body
