"""The summary ``repro run`` prints: rows grouped by the trial's comparison column.

The comparison column is what a trial's rows compare (two tracking methods, three action
policies, a number of features q): declared by the experiment, as ``TRIAL_COMPARE = {"trial
name": "column" or ("col", "col")}`` in its module or a ``compare`` attribute on the trial
function, or else the first of :data:`COMPARE_NAMES` (up to three) whose values differ
between rows. Each metric is shown per group as ``mean ± sd`` in plain numbers (never
scientific notation); a bool column as the rate of true values; a text column with a few
values as their shares. Columns that hold objects (not numbers or text) are left out and
named.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

#: columns that compare conditions, in the order they are looked for
COMPARE_NAMES = ("method", "policy", "controller", "variant", "mode", "task", "change", "q",
                 "sigma_px", "condition")
KEY_COLUMNS = ("trial", "seed")
GROUPS_PER_BLOCK = 6


def plain(x: Any) -> str:
    """A number as plain text: whole numbers without decimals, others to about 4 significant
    digits, no exponent (a value below 1e-6 in size shows as 0.000000)."""
    if x is None:
        return ""
    if isinstance(x, bool | np.bool_):
        return "true" if x else "false"
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    a = abs(x)
    digits = 1 if a >= 100 else 3 if a >= 1 else 4 if a >= 1e-3 else 6
    return f"{x:.{digits}f}"


def _scalar(v: Any) -> bool:
    return v is None or isinstance(v, bool | int | float | str | np.generic)


def comparison_columns(df: pd.DataFrame, declared: str | Sequence[str] | None = None
                       ) -> list[str]:
    """The columns to group ``df`` by (declared, else detected from :data:`COMPARE_NAMES`)."""
    if declared:
        cols = [declared] if isinstance(declared, str) else list(declared)
        return [c for c in cols if c in df.columns]
    out = []
    for c in COMPARE_NAMES:
        if c in df.columns and df[c].map(_scalar).all() and 2 <= df[c].nunique(dropna=False) \
                <= 30:
            out.append(c)
    return out[:3]


def _label(key: Any, cols: list[str]) -> str:
    key = key if isinstance(key, tuple) else (key,)
    return " ".join(f"{c}={plain(k) if not isinstance(k, str) else k}"
                    for c, k in zip(cols, key, strict=True))


def _cell(s: pd.Series, kind: str) -> str:
    s = s.dropna()
    if not len(s):
        return "-"
    if kind == "bool":
        return f"{100 * s.astype(bool).mean():.0f}%"
    if kind == "text":
        shares = s.astype(str).value_counts(normalize=True)
        return ", ".join(f"{v} {100 * p:.0f}%" for v, p in shares.head(3).items())
    x = s.astype(float)
    if len(x) > 1 and x.std() > 0:
        return f"{plain(x.mean())} ± {plain(x.std())}"
    return plain(x.mean())


def summarise(df: pd.DataFrame, declared: str | Sequence[str] | None = None) -> str:
    """The summary table of a sweep's rows (see the module docstring)."""
    if not len(df):
        return "no rows"
    cols = comparison_columns(df, declared)
    objects = [c for c in df.columns if not df[c].map(_scalar).all()]
    metrics: list[tuple[str, str, str]] = []  # (column, kind, label)
    constant = []
    for c in df.columns:
        if c in KEY_COLUMNS or c in cols or c in objects:
            continue
        s = df[c].dropna()
        if s.map(lambda v: isinstance(v, bool | np.bool_)).all() and len(s):
            metrics.append((c, "bool", f"{c} (rate)"))
        elif s.map(lambda v: isinstance(v, int | float | np.number)
                   and not isinstance(v, bool)).all() and len(s):
            metrics.append((c, "number", c))
        elif s.nunique() == 1:
            constant.append(f"{c}={s.iloc[0]}")
        elif s.nunique() <= 8:
            metrics.append((c, "text", c))
    groups = list(df.groupby(cols, sort=False, dropna=False)) if cols else [("all rows", df)]
    labels = [_label(k, cols) if cols else "all rows" for k, _ in groups]
    lines = []
    n_trials = df["trial"].nunique() if "trial" in df else len(df)
    head = (f"{n_trials} seed{'s' if n_trials != 1 else ''}, {len(df)} "
            f"row{'s' if len(df) != 1 else ''}")
    head += f"; compared by {', '.join(cols)}" if cols else ""
    head += f"; {', '.join(constant)}" if constant else ""
    lines.append(head)
    if len(groups) <= GROUPS_PER_BLOCK:  # one column per group, one row per metric
        table = [["", *labels], ["rows", *[str(len(g)) for _, g in groups]]]
        table += [[lbl, *[_cell(g[c], kind) for _, g in groups]] for c, kind, lbl in metrics]
    else:  # many groups: one row per group, one column per metric
        table = [[*cols, "rows", *[lbl for _, _, lbl in metrics]]]
        for key, g in groups:
            key = key if isinstance(key, tuple) else (key,)
            table.append([*(k if isinstance(k, str) else plain(k) for k in key), str(len(g)),
                          *[_cell(g[c], kind) for c, kind, _ in metrics]])
    lines += _aligned(table, left=1 if len(groups) <= GROUPS_PER_BLOCK else len(cols))
    if objects:
        lines.append(f"not shown (objects, not numbers): {', '.join(objects)}")
    return "\n".join(lines)


def _aligned(table: list[list[str]], left: int) -> list[str]:
    """``table`` as text lines: the first ``left`` columns left-aligned, the others right."""
    widths = [max(len(r[k]) for r in table) for k in range(len(table[0]))]
    return ["  ".join(cell.ljust(w) if k < left else cell.rjust(w)
                      for k, (cell, w) in enumerate(zip(r, widths, strict=True))).rstrip()
            for r in table]
