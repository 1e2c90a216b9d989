"""The expression language of claim rules: expressions (:func:`evaluate`) and templates
(:func:`render`) over recorded results, with resource limits.

Expressions are a small, safe subset of Python (names, numbers, strings, arithmetic,
comparisons, ``and``/``or``/``not``, ``a if c else b``, subscripts, lists and a few functions).
A rule file is data, not code, so evaluation has limits (:data:`MAX_SOURCE`,
:data:`MAX_NODES`, :data:`MAX_DEPTH`, :data:`MAX_INT_BITS`, :data:`MAX_LEN`, format width
and precision): nothing in a rule can hang the table or exhaust memory, and every failure is
one :class:`ClaimRuleError` line.

A recorded result that is NaN or infinite is an error naming it *when an expression reads
it* (the whole value, e.g. any element of a list it names), never a verdict. Only the names
read are checked, not every number of the results file: a file may record a NaN that no rule
uses (a diagnostic that is undefined for some seed) without blocking the table, and the error
then names the key and the expression that would have turned it into a verdict.
:mod:`repro.rules` (the rule files) re-exports these names.
"""

from __future__ import annotations

import ast
import functools
import math
import operator
import re
import reprlib
import statistics
from collections.abc import Mapping
from typing import Any

from repro.datafiles import non_finite


class ClaimRuleError(ValueError):
    """A claim rule is malformed, or cannot be evaluated on the recorded results."""


# --------------------------------------------------------------------------- expressions
#
# A rule file is data, not code: nothing in it may hang ``claims --check``, exhaust memory or
# end in a traceback. Every expression is parsed once (cached), checked against the grammar
# and these limits before it is evaluated, and every value it builds is checked against them
# as it is built; any failure is one ClaimRuleError line.

#: characters of one expression / of one template
MAX_SOURCE, MAX_TEMPLATE = 4_000, 20_000
#: syntax-tree nodes of one expression, and their nesting depth
MAX_NODES, MAX_DEPTH = 500, 40
#: bits of an integer an expression computes (about 1233 decimal digits)
MAX_INT_BITS = 4096
#: elements of a list or characters of a string an expression builds; of a rendered template
MAX_LEN = 100_000
#: ``{fields}`` of one template; width, precision of a format spec; digits of ``round``
MAX_FIELDS, MAX_WIDTH, MAX_PRECISION, MAX_ROUND_DIGITS = 200, 200, 50, 100


class _Limit(ArithmeticError):
    """A value an expression builds exceeds a limit."""


def _median(xs):
    return statistics.median(list(xs))


def _mean(xs):
    xs = list(xs)
    return sum(xs) / len(xs)


def _round(x, ndigits=None):
    if ndigits is None:
        return round(x)
    if isinstance(ndigits, bool) or not isinstance(ndigits, int) \
            or abs(ndigits) > MAX_ROUND_DIGITS:
        raise _Limit(f"round(x, n) needs a whole n with |n| <= {MAX_ROUND_DIGITS}, got "
                     f"{_short(ndigits)}")
    return round(x, ndigits)


def _sum(xs, start=0):
    xs = list(xs)
    if isinstance(start, list) or (xs and all(isinstance(x, list) for x in xs)):
        if not isinstance(start, list) and start != 0:
            raise TypeError("sum of lists needs a list start")
        start = [] if not isinstance(start, list) else start
        if not all(isinstance(x, list) for x in xs):
            raise TypeError("sum(lists, []) over something that is not a list")
        n = len(start) + sum(len(x) for x in xs)
        if n > MAX_LEN:
            raise _Limit(f"sum would build a list of {n} elements (limit {MAX_LEN})")
        return [e for part in (start, *xs) for e in part]
    return sum(xs, start)


FUNCTIONS = {"abs": abs, "min": min, "max": max, "round": _round, "len": len, "sum": _sum,
             "int": int, "float": float, "str": str, "all": all, "any": any,
             "median": _median, "mean": _mean, "isfinite": math.isfinite}
_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod,
           ast.Pow: operator.pow}
_CMPOPS = {ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt,
           ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
           ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b}
_UNARY = (ast.Not, ast.USub, ast.UAdd)
#: syntax-tree node types an expression may contain (the grammar)
_GRAMMAR = (ast.Expression, ast.Constant, ast.Name, ast.Load, ast.BinOp, ast.UnaryOp,
            ast.BoolOp, ast.And, ast.Or, ast.Compare, ast.IfExp, ast.Subscript, ast.List,
            ast.Tuple, ast.Call, *_BINOPS, *_CMPOPS, *_UNARY)
#: errors an evaluation can end in; each becomes one ClaimRuleError line
_EVAL_ERRORS = (TypeError, ValueError, KeyError, IndexError, ArithmeticError, AttributeError,
                RecursionError, MemoryError, statistics.StatisticsError)


_REPR = reprlib.Repr()
_REPR.maxstring, _REPR.maxlong, _REPR.maxlist, _REPR.maxdict, _REPR.maxother = 200, 60, 8, 6, 60


def _short(value: Any, n: int = 80) -> str:
    """``repr(value)`` on one line, at most ``n`` characters (long values abbreviated)."""
    try:
        text = _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a message must never fail
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= n else text[:n - 3] + "..."


def _one_line(text: Any) -> str:
    return " ".join(str(text).split())


def _int_bits(v: int) -> None:
    if v.bit_length() > MAX_INT_BITS:
        raise _Limit(f"an integer of {v.bit_length()} bits (limit {MAX_INT_BITS})")


def _size(v: Any, memo: dict[int, int]) -> int:
    """Elements and characters of ``v`` as if written out (a list repeated by reference counts
    every time), computed once per object and cut off above :data:`MAX_LEN`."""
    if isinstance(v, str):
        return len(v)
    if not isinstance(v, list | tuple | dict):
        return 1
    if id(v) in memo:
        return memo[id(v)]
    total = len(v)
    for x in (v.values() if isinstance(v, dict) else v):
        if total > MAX_LEN:
            break
        if isinstance(x, str | list | tuple | dict):
            total += _size(x, memo)
    memo[id(v)] = total
    return total


def _built(v: Any) -> Any:
    """``v`` if a value an expression built is within the limits, else :class:`_Limit`."""
    if isinstance(v, bool) or v is None or isinstance(v, float):
        return v
    if isinstance(v, int):
        _int_bits(v)
        return v
    if isinstance(v, complex):
        raise _Limit("a complex number (a negative number to a fractional power?)")
    if isinstance(v, str | list | tuple | dict):
        if _size(v, {}) > MAX_LEN:
            raise _Limit(f"a value of more than {MAX_LEN} elements or characters")
        return v
    raise _Limit(f"a {type(v).__name__}, which no expression may build")


def _binop(op: type, a: Any, b: Any) -> Any:
    """``a op b`` with its size checked before it is computed, and float overflow caught."""
    seqs = (str, list, tuple)
    if op is ast.Mult:
        for s, n in ((a, b), (b, a)):
            if isinstance(s, seqs) and isinstance(n, int):
                if len(s) * max(n, 0) > MAX_LEN:
                    raise _Limit(f"repeating a sequence of {len(s)} {n} times (limit "
                                 f"{MAX_LEN} elements)")
        if isinstance(a, int) and isinstance(b, int) and \
                a.bit_length() + b.bit_length() > MAX_INT_BITS + 1:
            raise _Limit(f"an integer product of about {a.bit_length() + b.bit_length()} bits "
                         f"(limit {MAX_INT_BITS})")
    elif op is ast.Pow:
        if isinstance(a, int) and isinstance(b, int) and b > 0 and abs(a) > 1 \
                and (abs(a).bit_length() - 1) * b > MAX_INT_BITS:
            raise _Limit(f"{_short(a, 20)} ** {_short(b, 20)}: an integer of more than "
                         f"{MAX_INT_BITS} bits")
    elif op is ast.Add:
        if isinstance(a, seqs) and isinstance(b, seqs) and len(a) + len(b) > MAX_LEN:
            raise _Limit(f"joining sequences of {len(a) + len(b)} elements (limit {MAX_LEN})")
    elif op is ast.Mod and isinstance(a, str | bytes):
        raise TypeError("'%' formatting of a string is not an expression; use a template "
                        "field {x:format}")
    v = _BINOPS[op](a, b)
    if isinstance(v, float) and not math.isfinite(v) and all(
            isinstance(x, int) or (isinstance(x, float) and math.isfinite(x)) for x in (a, b)):
        raise OverflowError(f"{_short(a, 30)} {_OPTEXT[op]} {_short(b, 30)} overflows to {v}")
    return _built(v)


_OPTEXT = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.FloorDiv: "//",
           ast.Mod: "%", ast.Pow: "**"}


def compile_expression(expr: str) -> ast.expr:
    """The syntax tree of ``expr``, checked against the grammar and the size limits.

    Raises
    ------
    ClaimRuleError
        for a syntax error, a construct outside the grammar, or an expression longer than
        :data:`MAX_SOURCE` characters, with more than :data:`MAX_NODES` nodes or nested
        deeper than :data:`MAX_DEPTH`.
    """
    if not isinstance(expr, str):
        raise ClaimRuleError(f"expected an expression (text), got {_short(expr)}")
    return _compile(expr)


@functools.lru_cache(maxsize=4096)
def _compile(expr: str) -> ast.expr:
    if len(expr) > MAX_SOURCE:
        raise ClaimRuleError(f"{_short(expr, 60)}: {len(expr)} characters, longer than the "
                             f"{MAX_SOURCE} an expression may have")
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except SyntaxError as exc:
        raise ClaimRuleError(f"cannot parse {_short(expr)}: {_one_line(exc.msg)}") from None
    except (RecursionError, MemoryError, ValueError):
        raise ClaimRuleError(f"cannot parse {_short(expr)}: nested too deeply") from None
    count, stack = 0, [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        count += 1
        if count > MAX_NODES:
            raise ClaimRuleError(f"{_short(expr)}: more than {MAX_NODES} syntax nodes")
        if depth > MAX_DEPTH:
            raise ClaimRuleError(f"{_short(expr)}: nested deeper than {MAX_DEPTH} levels")
        if not isinstance(node, _GRAMMAR):
            raise ClaimRuleError(f"{_short(expr)}: {_short(ast.unparse(node), 60)} is outside "
                                 "the allowed expressions")
        if isinstance(node, ast.Constant) and not (
                node.value is None or type(node.value) in (bool, int, float, str)):
            raise ClaimRuleError(f"{_short(expr)}: the constant {_short(node.value)} is "
                                 "outside the allowed expressions")
        if isinstance(node, ast.Constant) and type(node.value) is int \
                and node.value.bit_length() > MAX_INT_BITS:
            raise ClaimRuleError(f"{_short(expr)}: an integer constant of more than "
                                 f"{MAX_INT_BITS} bits")
        if isinstance(node, ast.Call) and not (
                isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS
                and not node.keywords):
            raise ClaimRuleError(f"{_short(expr)}: {_short(ast.unparse(node), 60)} is outside "
                                 f"the allowed expressions (functions: "
                                 f"{', '.join(FUNCTIONS)}; no keyword arguments)")
        children = list(ast.iter_child_nodes(node))
        if isinstance(node, ast.Call):
            children = node.args  # the function's Name is checked above
        stack.extend((c, depth + 1) for c in children)
    return tree.body


def evaluate(expr: str, names: Mapping[str, Any]) -> Any:
    """Evaluate a rule expression over ``names`` (the recorded results).

    A name whose value holds a NaN or an infinity is an error naming it (a non-finite result
    is never a verdict); so is a value the expression builds beyond the limits
    (:data:`MAX_INT_BITS`, :data:`MAX_LEN`) and a float operation that overflows.

    Raises
    ------
    ClaimRuleError
        one line, for a syntax error, a construct outside the allowed subset, an unknown name,
        a non-finite value read, a limit exceeded, or any error while evaluating.
    """
    tree = compile_expression(expr)
    try:
        return _eval(tree, names, expr, set())
    except ClaimRuleError:
        raise
    except _Limit as exc:
        raise ClaimRuleError(f"{_short(expr)}: over the limits: {_one_line(exc)}") from None
    except _EVAL_ERRORS as exc:
        raise ClaimRuleError(f"{_short(expr)}: {type(exc).__name__}: {_one_line(exc)}"
                             ) from None


def truth(expr: str, names: Mapping[str, Any]) -> bool:
    """:func:`evaluate` ``expr`` as a condition (a verdict, a check): a NaN is an error."""
    v = evaluate(expr, names)
    if isinstance(v, float) and math.isnan(v):
        raise ClaimRuleError(f"{_short(expr)}: is nan, not true or false")
    return bool(v)


def _name(node: ast.Name, names: Mapping[str, Any], expr: str, checked: set[str]) -> Any:
    if node.id in names:
        v = names[node.id]
        if node.id not in checked:
            bad = non_finite(v, node.id)
            if bad is not None:
                what = v if isinstance(v, float) else "nan or infinite"
                raise ClaimRuleError(f"{_short(expr)}: the recorded result {bad} is {what} "
                                     "(a value that is not finite is never a verdict)")
            checked.add(node.id)
        return v
    if node.id in ("True", "False", "None"):
        return {"True": True, "False": False, "None": None}[node.id]
    raise ClaimRuleError(f"{_short(expr)}: no recorded result named {node.id!r}")


def _eval(node: ast.AST, names: Mapping[str, Any], expr: str, checked: set[str]) -> Any:
    ev = lambda n: _eval(n, names, expr, checked)  # noqa: E731
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, ast.Name):
        return _name(node, names, expr, checked)
    if isinstance(node, ast.BinOp):
        return _binop(type(node.op), ev(node.left), ev(node.right))
    if isinstance(node, ast.UnaryOp):
        v = ev(node.operand)
        if isinstance(node.op, ast.Not):
            return not v
        return _built(-v if isinstance(node.op, ast.USub) else +v)
    if isinstance(node, ast.BoolOp):
        want = isinstance(node.op, ast.Or)  # And stops at the first falsy value, Or truthy
        v = not want
        for n in node.values:
            v = ev(n)
            if bool(v) == want:
                return v
        return v
    if isinstance(node, ast.Compare):
        left = ev(node.left)
        for op, comp in zip(node.ops, node.comparators, strict=True):
            right = ev(comp)
            if not _CMPOPS[type(op)](left, right):
                return False
            left = right
        return True
    if isinstance(node, ast.IfExp):
        return ev(node.body) if ev(node.test) else ev(node.orelse)
    if isinstance(node, ast.Subscript):
        if isinstance(node.slice, ast.Slice):
            raise ClaimRuleError(f"{_short(expr)}: slices are outside the allowed expressions")
        return ev(node.value)[ev(node.slice)]
    if isinstance(node, ast.List | ast.Tuple):
        return _built([ev(e) for e in node.elts])
    if isinstance(node, ast.Call):
        return _built(FUNCTIONS[node.func.id](*[ev(a) for a in node.args]))
    raise ClaimRuleError(f"{_short(expr)}: {_short(ast.unparse(node), 60)} is outside the "
                         "allowed expressions")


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


#: the format-spec mini-language, without nested fields
_SPEC = re.compile(r"(?:(?P<fill>.)?(?P<align>[<>=^]))?(?P<sign>[-+ ])?z?#?0?(?P<width>\d+)?"
                   r"[,_]?(?:\.(?P<precision>\d+))?[bcdeEfFgGnosxX%]?\Z", re.S)


def check_spec(spec: str) -> None:
    """A format spec of at most :data:`MAX_WIDTH` width and :data:`MAX_PRECISION` precision,
    in the standard mini-language (no nested fields); else ClaimRuleError."""
    m = _SPEC.match(spec)
    if m is None:
        raise ClaimRuleError(f"format spec {spec!r} is not of the form "
                             "[[fill]align][sign][#][0][width][,][.precision][type]")
    if m["width"] and int(m["width"]) > MAX_WIDTH:
        raise ClaimRuleError(f"format spec {spec!r}: width {int(m['width'])} is over the limit "
                             f"{MAX_WIDTH}")
    if m["precision"] and int(m["precision"]) > MAX_PRECISION:
        raise ClaimRuleError(f"format spec {spec!r}: precision {int(m['precision'])} is over "
                             f"the limit {MAX_PRECISION}")


def template_fields(template: str) -> tuple[tuple[str, str | None], ...]:
    """``template`` as parts: ``(text, None)`` for literal text, ``(expr, spec)`` for a field;
    every field's expression compiled and its spec checked (:func:`check_spec`)."""
    if not isinstance(template, str):
        raise ClaimRuleError(f"expected a template (text), got {_short(template)}")
    return _fields(template)


@functools.lru_cache(maxsize=1024)
def _fields(template: str) -> tuple[tuple[str, str | None], ...]:
    if len(template) > MAX_TEMPLATE:
        raise ClaimRuleError(f"template {_short(template, 60)}: {len(template)} characters, "
                             f"longer than the {MAX_TEMPLATE} a template may have")
    parts: list[tuple[str, str | None]] = []
    text: list[str] = []
    i, n = 0, len(template)
    while i < n:
        ch = template[i]
        if ch == "{" and template.startswith("{{", i):
            text.append("{")
            i += 2
        elif ch == "}" and template.startswith("}}", i):
            text.append("}")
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
                raise ClaimRuleError(f"unclosed '{{' in template {_short(template)}")
            expr, spec = _split_field(template[i + 1:j - 1])
            try:
                compile_expression(expr)
                check_spec(spec)
            except ClaimRuleError as exc:
                raise ClaimRuleError(f"template {_short(template, 60)}: field "
                                     f"{_short(template[i:j], 60)}: {exc}") from None
            if text:
                parts.append(("".join(text), None))
                text = []
            parts.append((expr, spec))
            if sum(s is not None for _, s in parts) > MAX_FIELDS:
                raise ClaimRuleError(f"template {_short(template, 60)}: more than "
                                     f"{MAX_FIELDS} fields")
            i = j
        elif ch == "}":
            raise ClaimRuleError(f"single '}}' in template {_short(template)}")
        else:
            text.append(ch)
            i += 1
    if text:
        parts.append(("".join(text), None))
    return tuple(parts)


def render(template: str, names: Mapping[str, Any]) -> str:
    """Fill ``{expression}`` / ``{expression:format}`` fields of ``template`` from ``names``.

    ``{{`` and ``}}`` stand for literal braces. A field whose value is not finite (NaN,
    infinity) is an error, never rendered; so is a rendered text longer than :data:`MAX_LEN`.
    """
    out, total = [], 0
    for expr, spec in template_fields(template):
        if spec is None:
            piece = expr
        else:
            value = evaluate(expr, names)
            bad = non_finite(value, "")
            if bad is not None:
                raise ClaimRuleError(f"template {_short(template, 60)}: {_short(expr)} is "
                                     f"{value if isinstance(value, float) else 'not finite'}"
                                     f"{' at ' + bad if bad else ''}: a value that is not "
                                     "finite is not rendered")
            try:
                piece = format(value, spec)
            except (ValueError, TypeError, OverflowError) as exc:
                raise ClaimRuleError(f"template {_short(template, 60)}: cannot format "
                                     f"{_short(expr)} = {_short(value)} with {spec!r}: "
                                     f"{_one_line(exc)}") from None
        total += len(piece)
        if total > MAX_LEN:
            raise ClaimRuleError(f"template {_short(template, 60)}: renders more than "
                                 f"{MAX_LEN} characters")
        out.append(piece)
    return "".join(out)
