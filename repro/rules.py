"""Claim rules: the expression language and the rule files it is written in.

A rule (one per item, in the ``"_claims"`` section of ``data/reference/<L>.json``) states
before the run how a paper's claim is judged: ``reproduced`` and ``partly`` are expressions
over the recorded results (:func:`evaluate`), ``ours``, ``criterion`` and ``explanation`` are
templates whose ``{expression}`` / ``{expression:format}`` fields are filled from the same
numbers (:func:`render`). :func:`load_rules` reads and validates them. The table that is
computed from them is :mod:`repro.claims`.

The expressions and templates, with their resource limits and the NaN rule, are
:mod:`repro.expressions` (re-exported here); every rule file is read by :mod:`repro.datafiles`
(one line per failure kind), and every expression and template of a rule is checked against
the grammar and the limits when the rule is loaded.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from repro.datafiles import read_json_object
from repro.expressions import (  # noqa: F401  (re-exported: the rule language's public names)
    FUNCTIONS,
    MAX_DEPTH,
    MAX_FIELDS,
    MAX_INT_BITS,
    MAX_LEN,
    MAX_NODES,
    MAX_PRECISION,
    MAX_ROUND_DIGITS,
    MAX_SOURCE,
    MAX_TEMPLATE,
    MAX_WIDTH,
    ClaimRuleError,
    _split_field,
    check_spec,
    compile_expression,
    evaluate,
    render,
    template_fields,
    truth,
)
from repro.paths import REFERENCE_DIR

KINDS = ("result", "by construction", "method check", "sanity")
NA_KINDS = KINDS[1:]
NA_LABEL = {"by construction": "by construction", "method check": "method check",
            "sanity": "configuration sanity check"}
RULE_FIELDS = {"claim", "paper", "kind", "reads", "criterion", "reproduced", "partly", "holds",
               "ours", "explanation", "rule_changed", "control", "cause"}
CAUSES = ("paper", "ours", "undecided")
#: the fields of a rule that decide its verdict (and its cause): what :func:`rule_hash` covers
VERDICT_FIELDS = ("kind", "reads", "reproduced", "partly", "holds", "cause")


# --------------------------------------------------------------------------- rules

def load_rules(letter: str | None = None, directory: Path = REFERENCE_DIR) -> dict[str, dict]:
    """The claim rules of paper ``letter`` (all papers when None), validated, keyed by item.

    Every file is read by :func:`repro.datafiles.read_json_object` (one line per failure: a
    directory, not UTF-8, truncated, not an object, a key twice in one object). An item's rule
    must sit in its own paper's file (``M-C1`` in ``M.json``), so an item cannot be ruled in
    two files; an item ruled twice is one error naming both places.
    """
    rules: dict[str, dict] = {}
    where: dict[str, str] = {}
    pattern = f"{letter}.json" if letter else "*.json"
    for path in sorted(Path(directory).glob(pattern)):
        data = read_json_object(path, "reference file", ClaimRuleError)
        claims = data.get("_claims", {})
        if claims is None:
            continue
        if not isinstance(claims, dict):
            raise ClaimRuleError(f"{path}: _claims: expected an object of rules by item, got "
                                 f"a {type(claims).__name__}")
        for item, rule in claims.items():
            if item in rules:
                raise ClaimRuleError(f"{path}: _claims.{item}: ruled twice (also in "
                                     f"{where[item]}); an item has one rule")
            _validate_rule(path, item, rule)
            rules[item], where[item] = rule, path.name
    return rules


def _validate_rule(path: Path, item: str, rule: Any) -> None:
    where = f"{path.name}: _claims.{item}"
    if not isinstance(rule, dict):
        raise ClaimRuleError(f"{where}: expected an object")
    if not item.startswith(f"{path.stem}-"):
        raise ClaimRuleError(f"{where}: an item of paper {path.stem!r} is named "
                             f"{path.stem}-..., so that no item is ruled in two files")
    unknown = set(rule) - RULE_FIELDS
    if unknown:
        raise ClaimRuleError(f"{where}: unknown fields {sorted(unknown)}")
    for f in ("claim", "paper", "kind", "criterion", "ours"):
        if not isinstance(rule.get(f), str) or not rule[f]:
            raise ClaimRuleError(f"{where}.{f}: required text")
    if rule["kind"] not in KINDS:
        raise ClaimRuleError(f"{where}.kind: {rule['kind']!r} is not one of {KINDS}")
    if rule["kind"] == "result":
        for f in ("reproduced", "partly"):
            if not isinstance(rule.get(f), str):
                raise ClaimRuleError(f"{where}.{f}: a result needs both rules "
                                     "(reproduced and partly)")
    elif "reproduced" in rule or "partly" in rule:
        raise ClaimRuleError(f"{where}: kind {rule['kind']!r} has verdict n/a; use 'holds' "
                             "for its check, not 'reproduced'/'partly'")
    reads = rule.get("reads", [item])
    if not (isinstance(reads, list) and reads and all(isinstance(r, str) for r in reads)):
        raise ClaimRuleError(f"{where}.reads: expected a non-empty list of item names")
    if "control" in rule:
        if rule["kind"] != "result":
            raise ClaimRuleError(f"{where}.control: only a 'result' rule has a verdict for a "
                                 "negative control to fail")
        if not isinstance(rule["control"], str) or not rule["control"]:
            raise ClaimRuleError(f"{where}.control: expected text naming the negative control")
    if "cause" in rule:
        cause = rule["cause"]
        if rule["kind"] != "result":
            raise ClaimRuleError(f"{where}.cause: only a 'result' rule can fail")
        if not isinstance(cause, dict) or not isinstance(cause.get("why"), str) \
                or not cause["why"]:
            raise ClaimRuleError(f"{where}.cause: expected an object with 'why' (a template "
                                 "naming the deciding experiment and its number) and optional "
                                 "'ours' and 'paper' expressions")
        extra = set(cause) - {"why", "ours", "paper"}
        if extra:
            raise ClaimRuleError(f"{where}.cause: unknown fields {sorted(extra)}")
        for f in ("ours", "paper"):
            if f in cause and not isinstance(cause[f], str):
                raise ClaimRuleError(f"{where}.cause.{f}: expected an expression")
    if "holds" in rule and not isinstance(rule["holds"], str):
        raise ClaimRuleError(f"{where}.holds: expected an expression")
    for f in ("explanation", "rule_changed"):
        if f in rule and not isinstance(rule[f], str):
            raise ClaimRuleError(f"{where}.{f}: expected text")
    # every expression and template parses within the grammar and the limits, at load time
    for f, text in _rule_expressions(rule):
        try:
            compile_expression(text)
        except ClaimRuleError as exc:
            raise ClaimRuleError(f"{where}.{f}: {exc}") from None
    for f, text in _rule_templates(rule):
        try:
            template_fields(text)
        except ClaimRuleError as exc:
            raise ClaimRuleError(f"{where}.{f}: {exc}") from None


def _rule_expressions(rule: Mapping[str, Any]) -> list[tuple[str, str]]:
    out = [(f, rule[f]) for f in ("reproduced", "partly", "holds") if f in rule]
    cause = rule.get("cause") or {}
    return out + [(f"cause.{f}", cause[f]) for f in ("ours", "paper") if f in cause]


def _rule_templates(rule: Mapping[str, Any]) -> list[tuple[str, str]]:
    out = [(f, rule[f]) for f in ("ours", "criterion", "explanation") if f in rule]
    cause = rule.get("cause") or {}
    return out + ([("cause.why", cause["why"])] if "why" in cause else [])


def rule_hash(rule: Mapping[str, Any]) -> str:
    """A short SHA-256 of the fields of ``rule`` that decide its verdict and cause
    (:data:`VERDICT_FIELDS`; not the prose of ``ours``, ``criterion`` or ``explanation``).

    :func:`repro.reference.record` stores it with an item's results, and
    :func:`repro.claims.verify_table` fails when a rule changed after the results it judges
    were recorded without a ``rule_changed`` note saying so (pre-registration)."""
    import hashlib

    logic = {f: rule[f] for f in VERDICT_FIELDS if f in rule}
    if "cause" in logic:  # its deciding expressions, not the prose of its 'why'
        logic["cause"] = {k: v for k, v in logic["cause"].items() if k != "why"}
    text = json.dumps(logic, sort_keys=True, ensure_ascii=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def cause_of(rule: Mapping[str, Any], names: Mapping[str, Any]) -> str:
    """``"ours"`` when the rule's ``cause.ours`` expression holds on ``names``, else
    ``"paper"`` when ``cause.paper`` holds, else ``"undecided"``."""
    cause = rule["cause"]
    if "ours" in cause and truth(cause["ours"], names):
        return "ours"
    if "paper" in cause and truth(cause["paper"], names):
        return "paper"
    return "undecided"

