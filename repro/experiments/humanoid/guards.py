"""Guards of notebook 05: every recorded value a rule or template reads has a ``check`` entry.

:func:`check_recorded` checks each exact (non-spread) entry ``<ITEM>/<name>`` of
``data/reference/H.json`` against ``values[name]``, as the number :func:`as_number` makes of
it: a side (left, middle, right) as its index, other text as its CRC-32 (any change of the
text fails), a NaN (e.g. the mean loss distance when no walk is lost) as :data:`NAN_CODE`.
The spread entries (statistics over seeds) are checked by the notebook with
:func:`repro.reference.check_spread` on the per-run values.
"""

from __future__ import annotations

import math
import zlib

from repro.humanoid.evaluate import SIDES
from repro.reference import check, load_references

NAN_CODE = -999.0  # how a recorded NaN is stored in an exact entry


def as_number(value) -> float:
    """A recorded value as the number its reference entry holds."""
    if isinstance(value, str):
        return float(SIDES.index(value)) if value in SIDES else \
            float(zlib.crc32(value.encode("utf-8")))
    x = float(value)
    return NAN_CODE if math.isnan(x) else x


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
