"""Every value a claim rule reads is guarded by a notebook check.

A rule's expressions (``reproduced``, ``partly``, ``holds``, ``cause.ours``/``paper``) and its
templates (``ours``, ``criterion``, ``explanation``, ``cause.why``) read names from recorded
results. If a name has no reference entry (``<ITEM>/<name>`` in ``data/reference/<L>.json``,
checked by ``check`` or ``check_spread`` when the notebook runs), a changed number changes the
table's text with every check green. This test lists the names every rule reads and fails for
any without a guard. ``PENDING`` holds the names found unguarded when the test was written;
each paper's list is to be emptied (add the check, or stop reading the name), and the test
also fails when a pending name has meanwhile been guarded, so the list only shrinks.
"""

import ast
import json
from pathlib import Path

import pytest

from repro import registry
from repro.paths import REFERENCE_DIR
from repro.reference import load_references
from repro.rules import FUNCTIONS, _split_field, load_rules


def expression_names(expr: str) -> set[str]:
    return {n.id for n in ast.walk(ast.parse(expr.strip(), mode="eval"))
            if isinstance(n, ast.Name)} - {"True", "False", "None"} - set(FUNCTIONS)


def template_names(template: str) -> set[str]:
    s, out, depth, start = template.replace("{{", "").replace("}}", ""), set(), 0, 0
    for k, ch in enumerate(s):
        if ch == "{":
            start = k if depth == 0 else start
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                out |= expression_names(_split_field(s[start + 1:k])[0])
    return out


def rule_names(rule: dict) -> set[str]:
    names = set()
    for f in ("reproduced", "partly", "holds"):
        if f in rule:
            names |= expression_names(rule[f])
    for f in ("ours", "criterion", "explanation"):
        names |= template_names(rule.get(f, ""))
    cause = rule.get("cause") or {}
    for f in ("ours", "paper"):
        if f in cause:
            names |= expression_names(cause[f])
    return names | template_names(cause.get("why", ""))


def prefixes(item: str, rule: dict) -> set[str]:
    """Reference-key prefixes that may guard a name of ``item``'s rule: the items it reads
    (``M-F5_F6`` and ``M-F5/F6`` alike) and their first part (``M-F5``)."""
    out = set()
    for src in [item, *rule.get("reads", [item])]:
        for s in (src, src.replace("_", "/")):
            out |= {s, s.split("/")[0]}
    return out


def unguarded(letter: str, directory: Path = REFERENCE_DIR) -> set[str]:
    """``"<ITEM>:<name>"`` for every name a rule of paper ``letter`` in ``directory`` reads
    that no reference entry in ``directory`` guards."""
    refs = load_references(directory)
    out = set()
    for item, rule in load_rules(letter, directory).items():
        pre = prefixes(item, rule)
        out |= {f"{item}:{n}" for n in rule_names(rule) if not any(f"{p}/{n}" in refs
                                                                    for p in pre)}
    return out


def check_guards(letter: str, pending: set[str], directory: Path = REFERENCE_DIR) -> None:
    """Fail (AssertionError) for a name no entry guards that is not pending, and for a
    pending name that is guarded now (or no longer read)."""
    now = unguarded(letter, directory)
    new = sorted(now - pending)
    assert not new, (f"paper {letter}: rules read names no reference entry guards: {new}; add a "
                     "check or check_spread entry <ITEM>/<name> in data/reference "
                     f"{letter}.json (notebook check), or stop reading the name")
    done = sorted(pending - now)
    assert not done, (f"paper {letter}: {done} are guarded now (or no longer read): remove "
                      "them from PENDING in tests/test_guards.py")


#: unguarded when this test was written; to be emptied (see the module doc)
PENDING: dict[str, set[str]] = {
    "P": set(),
    "T": set(),
    "H": set(),
}


PAPER_LETTERS = [p.letter for p in registry.papers() if p.is_paper]


@pytest.mark.parametrize("letter", PAPER_LETTERS)
def test_every_name_a_rule_reads_is_guarded_by_a_check(letter):
    check_guards(letter, PENDING.get(letter, set()))


def test_the_name_finder_sees_expressions_templates_and_causes():
    rule = {"reproduced": "a > 1 and median(xs) < b", "partly": "True", "ours": "{c:.0%} {{d}}",
            "criterion": "{'x' if e else 'y'}", "cause": {"ours": "f", "why": "{g[0]}"}}
    assert rule_names(rule) == {"a", "xs", "b", "c", "e", "f", "g"}


# --------------------------------------------------------------------------- not vacuous

RULE = {"claim": "c", "paper": "p", "kind": "result", "criterion": "within {tol}",
        "reproduced": "abs(x - 1) <= tol", "partly": "x > 0", "ours": "{x:.2f}",
        "explanation": "{'high' if x > 1 else 'low'} ({n} runs)",
        "cause": {"ours": "d > 0", "why": "deciding {e}"}}
GUARDS = {"X-1/x": {"expected": 1.0, "abs_tol": 0.1}, "X-1/tol": {"min": 0},
          "X-1/n": {"expected": 5, "abs_tol": 0}, "X-1/d": {"min": -1}, "X-1/e": {"max": 9}}


def _plant(tmp_path, rule=RULE, guards=GUARDS, item="X-1"):
    (tmp_path / "X.json").write_text(json.dumps({**guards, "_claims": {item: rule}}))
    return tmp_path


def test_a_fully_guarded_rule_passes(tmp_path):
    d = _plant(tmp_path)
    assert unguarded("X", d) == set()
    check_guards("X", set(), d)


@pytest.mark.parametrize("name", sorted(GUARDS))
def test_an_unguarded_name_planted_in_a_rule_fails_the_check(tmp_path, name):
    """Remove the guard of each name in turn: the check names exactly that one."""
    d = _plant(tmp_path, guards={k: v for k, v in GUARDS.items() if k != name})
    short = name.split("/", 1)[1]
    assert unguarded("X", d) == {f"X-1:{short}"}
    with pytest.raises(AssertionError, match=f"X-1:{short}"):
        check_guards("X", set(), d)
    check_guards("X", {f"X-1:{short}"}, d)  # pending: tolerated, until it is guarded


@pytest.mark.parametrize("field, text", [("reproduced", "y > 0"), ("partly", "y > 0"),
                                         ("ours", "{y}"), ("criterion", "{y:.0%}"),
                                         ("explanation", "{'a' if y else 'b'}")])
def test_a_new_name_in_any_field_fails_the_check(tmp_path, field, text):
    d = _plant(tmp_path, rule={**RULE, field: text if field not in ("reproduced", "partly")
                               else f"{RULE[field]} and {text}"})
    assert "X-1:y" in unguarded("X", d)
    with pytest.raises(AssertionError, match="X-1:y"):
        check_guards("X", set(), d)


def test_a_name_in_a_holds_or_cause_expression_fails_the_check(tmp_path):
    na = {k: v for k, v in RULE.items() if k not in ("reproduced", "partly", "cause")}
    d = _plant(tmp_path, rule={**na, "kind": "sanity", "holds": "z == 1"})
    assert unguarded("X", d) == {"X-1:z"}
    d = _plant(tmp_path, rule={**RULE, "cause": {"paper": "w > 0", "why": "{e}"}})
    assert unguarded("X", d) == {"X-1:w"}


def test_a_guard_of_another_item_does_not_count_but_one_of_an_item_read_does(tmp_path):
    guards = {**{k: v for k, v in GUARDS.items() if k != "X-1/n"}, "X-2/n": {"min": 0}}
    d = _plant(tmp_path, guards=guards)
    assert unguarded("X", d) == {"X-1:n"}
    d = _plant(tmp_path, rule={**RULE, "reads": ["X-1", "X-2"]}, guards=guards)
    assert unguarded("X", d) == set()
    d = _plant(tmp_path, rule={**RULE, "reads": ["X-F5_F6"]},  # read as X-F5_F6 or X-F5/F6
               guards={**{k: v for k, v in GUARDS.items() if k != "X-1/n"},
                       "X-F5/F6/n": {"min": 0}})
    assert unguarded("X", d) == set()


def test_a_pending_name_that_is_guarded_now_fails_the_check(tmp_path):
    d = _plant(tmp_path)
    with pytest.raises(AssertionError, match=r"\['X-1:x'\] are guarded now"):
        check_guards("X", {"X-1:x"}, d)


def test_the_shipped_check_is_not_vacuous():
    """Every paper has rules that read names, and the unguarded ones are a proper part."""
    refs = load_references()
    assert refs
    for letter in PAPER_LETTERS:
        rules = load_rules(letter)
        names = {f"{i}:{n}" for i, r in rules.items() for n in rule_names(r)}
        assert rules and names, letter
        assert unguarded(letter) < names or not unguarded(letter), letter


# --------------------------------------------------------------------------- robustness verdicts

@pytest.mark.parametrize("letter", PAPER_LETTERS)
def test_robustness_verdicts_read_the_guarded_rules(letter):
    """A robustness study recomputes verdicts with the table's own rules
    (:func:`repro.robustness.core.verdicts` evaluates ``load_rules(letter)``), so the names it
    reads are the names the guard above checks, provided every item it recomputes is a
    result rule of the paper: each study item is one, and no item is recomputed twice."""
    from repro.robustness import STUDIES

    rules = load_rules(letter)
    if letter not in STUDIES:
        return
    items = STUDIES[letter]().items
    assert items and len(set(items)) == len(items)
    for item in items:
        assert item in rules, f"{letter} study recomputes {item}, which has no rule"
        assert rules[item]["kind"] == "result", f"{item}: no verdict for a study to vary"


def test_robustness_verdicts_are_evaluated_with_the_table_rules(monkeypatch):
    """verdicts() reads the rules through load_rules: a planted rule is the one applied."""
    from repro.robustness import core

    seen = []

    def rules_of(letter):
        seen.append(letter)
        return {"X-1": {"kind": "result", "reproduced": "x > 1", "partly": "x > 0"}}

    monkeypatch.setattr("repro.claims.load_rules", rules_of)
    assert core.verdicts({"X-1": {"x": 0.5}}, "X") == {"X-1": {"verdict": "partly"}}
    assert seen == ["X"]
