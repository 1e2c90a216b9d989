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

import pytest

from repro import registry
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


def unguarded(letter: str) -> set[str]:
    refs = load_references()
    out = set()
    for item, rule in load_rules(letter).items():
        pre = prefixes(item, rule)
        out |= {f"{item}:{n}" for n in rule_names(rule) if not any(f"{p}/{n}" in refs
                                                                    for p in pre)}
    return out


#: unguarded when this test was written; to be emptied (see the module doc)
PENDING: dict[str, set[str]] = {
    "P": {
        "P-C2:exact_150_ms", "P-C2:exponent_I_snapped", "P-C2:kernel_150_ms",
        "P-C2:kernel_5000_ms", "P-C2:limit_150_ms", "P-C2:limit_5000_ms", "P-C2:literal_s",
        "P-C2:sizes_I", "P-C2:sizes_J", "P-C2:snapped_150_ms",
    },
    "T": set(),
    "H": set(),
}


@pytest.mark.parametrize("letter", [p.letter for p in registry.papers() if p.is_paper])
def test_every_name_a_rule_reads_is_guarded_by_a_check(letter):
    now = unguarded(letter)
    pending = PENDING.get(letter, set())
    new = sorted(now - pending)
    assert not new, (f"paper {letter}: rules read names no reference entry guards: {new}; add a "
                     "check or check_spread entry <ITEM>/<name> in data/reference "
                     f"{letter}.json (notebook check), or stop reading the name")
    done = sorted(pending - now)
    assert not done, (f"paper {letter}: {done} are guarded now (or no longer read): remove "
                      "them from PENDING in tests/test_guards.py")


def test_the_name_finder_sees_expressions_templates_and_causes():
    rule = {"reproduced": "a > 1 and median(xs) < b", "partly": "True", "ours": "{c:.0%} {{d}}",
            "criterion": "{'x' if e else 'y'}", "cause": {"ours": "f", "why": "{g[0]}"}}
    assert rule_names(rule) == {"a", "xs", "b", "c", "e", "f", "g"}
