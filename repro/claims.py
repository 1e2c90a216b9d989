"""The reproduction table, computed: every row rendered from a stated rule and recorded results.

Each paper's reference file ``data/reference/<L>.json`` carries, next to its accepted values,
a top-level ``"_claims"`` object with one rule per item, written before the run::

    "M-C1": {
      "claim": "state-change detection accuracy",
      "paper": "82%",
      "kind": "result",
      "reads": ["M-C1"],
      "criterion": "|ours - 82%| <= 10 points; partly: <= 20 points",
      "reproduced": "abs(accuracy_mean - 0.82) <= 0.10",
      "partly": "abs(accuracy_mean - 0.82) <= 0.20",
      "ours": "{accuracy_mean:.0%} ({n_seeds} seeds)",
      "explanation": "{'above' if accuracy_mean > 0.82 else 'below'} the paper's value"
    }

``kind`` is ``"result"`` for a claim the paper makes about the world (the verdict is
``reproduced`` when the first expression holds, else ``partly`` when the second holds, else
``not reproduced``) or one of :data:`NA_KINDS` for a value that follows from our own
configuration (verdict ``n/a``; an optional ``"holds"`` expression must be true, or the row
refuses to render). ``reads`` names the items whose ``results/<ITEM>.json`` (written by
:func:`repro.reference.record`) supply the names used by the expressions; it defaults to the
item itself. ``rule_changed``, if present, says what a rule was before it was changed after
seeing results; it is appended to the explanation.

Expressions are a small, safe subset of Python (names, numbers, strings, arithmetic,
comparisons, ``and``/``or``/``not``, ``a if c else b``, subscripts, lists and a few functions);
``ours``, ``criterion`` and ``explanation`` are templates whose ``{expression}`` or
``{expression:format}`` fields are filled from the same numbers, so the text changes when they
do.

The stored table ``data/reference/claims.csv`` is what notebooks write via
:func:`write_claims`; ``tests/test_claims.py`` re-renders every row from ``results/`` and the
rules and fails on any row that does not follow (a typed-in or stale row).
"""

from __future__ import annotations

import ast
import json
import math
import operator
import statistics
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from repro.paths import REFERENCE_DIR, results_search_path
from repro.reference import CLAIM_COLUMNS, VERDICTS, load_claims, update_claims

KINDS = ("result", "by construction", "method check", "sanity")
NA_KINDS = KINDS[1:]
NA_LABEL = {"by construction": "by construction", "method check": "method check",
            "sanity": "configuration sanity check"}
RULE_FIELDS = {"claim", "paper", "kind", "reads", "criterion", "reproduced", "partly", "holds",
               "ours", "explanation", "rule_changed"}
LEGEND = {
    "reproduced": "our result meets the rule stated for the paper's claim",
    "partly": "it meets the weaker rule only (part of the claim holds, or holds less strongly)",
    "not reproduced": "it meets neither rule",
    "n/a": "not a claim about the world: the value follows from our own configuration "
           "(by construction, a method check or a configuration sanity check)",
}


class ClaimRuleError(ValueError):
    """A claim rule is malformed, or cannot be evaluated on the recorded results."""


# --------------------------------------------------------------------------- expressions

def _median(xs):
    return statistics.median(list(xs))


def _mean(xs):
    xs = list(xs)
    return sum(xs) / len(xs)


FUNCTIONS = {"abs": abs, "min": min, "max": max, "round": round, "len": len, "sum": sum,
             "int": int, "float": float, "str": str, "all": all, "any": any,
             "median": _median, "mean": _mean, "isfinite": math.isfinite}
_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod,
           ast.Pow: operator.pow}
_CMPOPS = {ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt,
           ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
           ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b}


def evaluate(expr: str, names: Mapping[str, Any]) -> Any:
    """Evaluate a rule expression over ``names`` (the recorded results).

    Raises
    ------
    ClaimRuleError
        for a syntax error, a construct outside the allowed subset, or an unknown name.
    """
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except SyntaxError as exc:
        raise ClaimRuleError(f"cannot parse {expr!r}: {exc.msg}") from None
    return _eval(tree.body, names, expr)


def _eval(node: ast.AST, names: Mapping[str, Any], expr: str) -> Any:
    ev = lambda n: _eval(n, names, expr)  # noqa: E731
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, ast.Name):
        if node.id in names:
            return names[node.id]
        if node.id in ("True", "False", "None"):
            return {"True": True, "False": False, "None": None}[node.id]
        raise ClaimRuleError(f"{expr!r}: no recorded result named {node.id!r}")
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        return _BINOPS[type(node.op)](ev(node.left), ev(node.right))
    if isinstance(node, ast.UnaryOp):
        v = ev(node.operand)
        if isinstance(node.op, ast.Not):
            return not v
        if isinstance(node.op, ast.USub):
            return -v
        if isinstance(node.op, ast.UAdd):
            return +v
    if isinstance(node, ast.BoolOp):
        if isinstance(node.op, ast.And):
            v = True
            for n in node.values:
                v = ev(n)
                if not v:
                    return v
            return v
        v = False
        for n in node.values:
            v = ev(n)
            if v:
                return v
        return v
    if isinstance(node, ast.Compare):
        left = ev(node.left)
        for op, comp in zip(node.ops, node.comparators, strict=True):
            right = ev(comp)
            if type(op) not in _CMPOPS:
                break
            if not _CMPOPS[type(op)](left, right):
                return False
            left = right
        else:
            return True
    if isinstance(node, ast.IfExp):
        return ev(node.body) if ev(node.test) else ev(node.orelse)
    if isinstance(node, ast.Subscript):
        return ev(node.value)[ev(node.slice)]
    if isinstance(node, ast.List | ast.Tuple):
        return [ev(e) for e in node.elts]
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id in FUNCTIONS and not node.keywords):
        return FUNCTIONS[node.func.id](*[ev(a) for a in node.args])
    raise ClaimRuleError(f"{expr!r}: {ast.unparse(node)!r} is outside the allowed expressions")


def _split_field(field: str) -> tuple[str, str]:
    """Split ``expr:format`` at the last top-level colon outside brackets and quotes."""
    depth, quote, cut = 0, None, -1
    for i, ch in enumerate(field):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == ":" and depth == 0:
            cut = i
    return (field, "") if cut < 0 else (field[:cut], field[cut + 1:])


def render(template: str, names: Mapping[str, Any]) -> str:
    """Fill ``{expression}`` / ``{expression:format}`` fields of ``template`` from ``names``.

    ``{{`` and ``}}`` stand for literal braces.
    """
    out, i, n = [], 0, len(template)
    while i < n:
        ch = template[i]
        if ch == "{" and template.startswith("{{", i):
            out.append("{")
            i += 2
        elif ch == "}" and template.startswith("}}", i):
            out.append("}")
            i += 2
        elif ch == "{":
            depth, j, quote = 1, i + 1, None
            while j < n and depth:
                c = template[j]
                if quote:
                    quote = None if c == quote else quote
                elif c in "'\"":
                    quote = c
                elif c == "{":
                    depth += 1
                elif c == "}":
                    depth -= 1
                j += 1
            if depth:
                raise ClaimRuleError(f"unclosed '{{' in template {template!r}")
            expr, spec = _split_field(template[i + 1:j - 1])
            value = evaluate(expr, names)
            try:
                out.append(format(value, spec))
            except (ValueError, TypeError) as exc:
                raise ClaimRuleError(f"{template!r}: cannot format {expr!r} = {value!r} "
                                     f"with {spec!r}: {exc}") from None
            i = j
        elif ch == "}":
            raise ClaimRuleError(f"single '}}' in template {template!r}")
        else:
            out.append(ch)
            i += 1
    return "".join(out)


# --------------------------------------------------------------------------- rules

def load_rules(letter: str | None = None, directory: Path = REFERENCE_DIR) -> dict[str, dict]:
    """The claim rules of paper ``letter`` (all papers when None), validated, keyed by item."""
    rules: dict[str, dict] = {}
    pattern = f"{letter}.json" if letter else "*.json"
    for path in sorted(Path(directory).glob(pattern)):
        data = json.loads(path.read_text())
        for item, rule in (data.get("_claims") or {}).items():
            _validate_rule(path, item, rule)
            rules[item] = rule
    return rules


def _validate_rule(path: Path, item: str, rule: Any) -> None:
    where = f"{path.name}: _claims.{item}"
    if not isinstance(rule, dict):
        raise ClaimRuleError(f"{where}: expected an object")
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


def read_results(items: list[str], search: list[Path] | None = None) -> dict[str, Any]:
    """The recorded results of ``items``, merged into one namespace (keys must not collide)."""
    from repro.reference import result_path

    search = results_search_path() if search is None else search
    names: dict[str, Any] = {}
    for item in items:
        for d in search:
            p = result_path(item, d)
            if p.exists():
                break
        else:
            raise ClaimRuleError(f"{item}: no recorded results ({result_path(item, search[0])})")
        data = json.loads(p.read_text())
        clash = set(data) & set(names)
        if clash:
            raise ClaimRuleError(f"{item}: result keys {sorted(clash)} also in another file "
                                 "this rule reads")
        names.update(data)
    return names


def render_row(item: str, rule: dict, search: list[Path] | None = None) -> dict[str, str]:
    """One row of the reproduction table, computed from ``rule`` and the recorded results."""
    names = read_results(rule.get("reads", [item]), search)
    try:
        if rule["kind"] == "result":
            if evaluate(rule["reproduced"], names):
                verdict = "reproduced"
            elif evaluate(rule["partly"], names):
                verdict = "partly"
            else:
                verdict = "not reproduced"
        else:
            if "holds" in rule and not evaluate(rule["holds"], names):
                raise ClaimRuleError(f"{item}: its {NA_LABEL[rule['kind']]} "
                                     f"{rule['holds']!r} does not hold")
            verdict = "n/a"
        explanation = render(rule.get("explanation", ""), names)
        if rule["kind"] != "result":
            label = NA_LABEL[rule["kind"]]
            explanation = f"{label[0].upper()}{label[1:]}" + (f": {explanation}"
                                                              if explanation else ".")
        if rule.get("rule_changed"):
            sep = " " if explanation.endswith(".") else (". " if explanation else "")
            explanation += f"{sep}Rule changed after seeing results: {rule['rule_changed']}"
        row = dict(item=item, claim=rule["claim"], paper=rule["paper"],
                   ours=render(rule["ours"], names), criterion=render(rule["criterion"], names),
                   verdict=verdict, explanation=explanation)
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


def write_claims(letter: str, path: Path | None = None,
                 directory: Path = REFERENCE_DIR) -> pd.DataFrame:
    """Render paper ``letter``'s rows and write them into the reproduction table.

    Returns the rows (a notebook cell ending in ``write_claims("M")`` shows them).
    """
    df = render_rows(letter, directory=directory)
    if df.empty:
        raise ClaimRuleError(f"no claim rules for paper {letter!r} in {REFERENCE_DIR}")
    update_claims(df.to_dict("records"), letter, path)
    return df[["item", "paper", "ours", "verdict"]]


def verify_table(path: Path, search: list[Path] | None = None,
                 directory: Path = REFERENCE_DIR) -> list[str]:
    """Differences between the stored table at ``path`` and the rows the rules compute.

    Returns one line per problem: a row without a rule, a rule without a row, or a field that
    does not follow from the recorded results.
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
        except ClaimRuleError as exc:
            problems.append(str(exc))
            continue
        for c in CLAIM_COLUMNS:
            if str(r[c]) != want[c]:
                problems.append(f"{item}: {c} is {r[c]!r} but the rule gives {want[c]!r}")
    for item in sorted(set(rules) - seen):
        problems.append(f"{item}: rule has no row in the table (notebook not run?)")
    return problems


# --------------------------------------------------------------------------- the README table

def item_order(item: str) -> tuple:
    """Paper order (W, M, K, P, T, H), then figures and tables before claims, by number."""
    import re

    order = "WMKPTH"
    letter, _, rest = item.partition("-")
    kind_rank = {"T": 0, "F": 1, "A": 2, "M": 3, "C": 4}
    m = re.match(r"([A-Z]+)(\d*)", rest)
    kind, num = (m.group(1), int(m.group(2)) if m.group(2) else 0) if m else (rest, 0)
    return (order.index(letter) if letter in order else len(order),
            kind_rank.get(kind, 5), num, item)


def summary_line(df: pd.DataFrame) -> str:
    """One line of counts per verdict, e.g. ``21 rows: 9 reproduced, 5 partly, ...``."""
    counts = df["verdict"].value_counts()
    parts = [f"{int(counts.get(v, 0))} {v}" for v in VERDICTS if counts.get(v, 0)]
    return f"{len(df)} rows: " + ", ".join(parts)


def claims_markdown(path: Path | None = None) -> str:
    """The reproduction table as Markdown in paper order, with a count line and a legend."""
    from repro.reference import CLAIMS_FILE

    df = load_claims(CLAIMS_FILE if path is None else path)
    df = df.iloc[sorted(range(len(df)), key=lambda i: item_order(df.iloc[i]["item"]))]
    legend = "; ".join(f"**{v}**: {LEGEND[v]}" for v in VERDICTS)
    head = (f"{summary_line(df)}.\n\n{legend}.\n\n"
            "| " + " | ".join(CLAIM_COLUMNS) + " |\n|" + "---|" * len(CLAIM_COLUMNS) + "\n")
    body = "".join("| " + " | ".join(str(r[c]).replace("|", "\\|").replace("\n", " ")
                                     for c in CLAIM_COLUMNS) + " |\n" for _, r in df.iterrows())
    return head + body
