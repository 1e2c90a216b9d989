"""Guards of notebook 05: every recorded value a rule or template reads has a ``check`` entry.

:func:`check_recorded` checks each exact (non-spread) entry ``<ITEM>/<name>`` of
``data/reference/H.json`` against ``values[name]``; winners and sides (text) are checked as
their index in (left, middle, right). The spread entries (statistics over seeds) are checked
by the notebook with :func:`repro.reference.check_spread` on the per-run values.
"""

from __future__ import annotations

from repro.humanoid.evaluate import SIDES
from repro.reference import check, load_references


def as_number(value):
    """A recorded value as the number its reference entry holds (a side as its index)."""
    if isinstance(value, str):
        if value not in SIDES:
            raise ValueError(f"{value!r}: only sides ({', '.join(SIDES)}) are checked as text")
        return SIDES.index(value)
    return value


def exact_keys(item: str, references: dict | None = None) -> list[str]:
    """The names of ``item``'s exact (non-spread) reference entries."""
    refs = load_references() if references is None else references
    pre = f"{item}/"
    return sorted(k[len(pre):] for k, e in refs.items()
                  if k.startswith(pre) and "spread" not in e)


def check_recorded(item: str, values: dict, *, references: dict | None = None) -> int:
    """Check every exact entry of ``item`` against ``values``; return how many were checked.

    Raises KeyError naming the first entry whose value ``values`` does not hold."""
    refs = load_references() if references is None else references
    names = exact_keys(item, refs)
    for name in names:
        if name not in values:
            raise KeyError(f"{item}/{name}: a reference entry without a recorded value")
        check(f"{item}/{name}", as_number(values[name]), references=refs)
    return len(names)
