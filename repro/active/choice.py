"""Which evaluation of H(u) the experiments use, and the rule that chooses the action.

The choice rule (Porta et al. 2003, Fig. 1, "If h < h* then h* <- h, u* <- u"): in exact
arithmetic the strict comparison selects the first action with the minimum H. In floating
point two actions whose H are equal in exact arithmetic (a symmetric belief, two pans that
see the same training views) differ by rounding, which then decides, and two correct
evaluations that add the same terms in a different order (the literal loop, the numpy and the
compiled versions) can decide differently. :func:`select_action` therefore takes the lowest
action index among those within :data:`SELECT_RTOL` of the minimum (relative, with an
absolute floor of the same size for |H| < 1). Every evaluation returns H for all actions and
every caller chooses with this one function, so two evaluations that agree to well within the
tolerance (1e-13 here against 1e-9) choose the same action by construction, unless an action
lies within their disagreement of the tolerance boundary itself.

:func:`entropy_fast` is the exact H(u) the experiments call: the compiled kernel
(:func:`repro.active.kernel.entropy_exact`).
"""

from __future__ import annotations

import numpy as np

from repro.active.kernel import entropy_exact
from repro.active.model import EntropyModel

__all__ = ["SELECT_RTOL", "entropy_fast", "select_action", "tied_actions"]

#: actions within this relative distance of the minimum H(u) count as tied (lowest index wins)
SELECT_RTOL = 1e-9


def tied_actions(h) -> np.ndarray:
    """Indices of the actions whose H(u) lies within the tolerance of the minimum:
    ``h <= min h + SELECT_RTOL * max(1, |min h|)`` (NaN entries never)."""
    h = np.asarray(h, dtype=np.float64)
    if h.ndim != 1 or h.size == 0 or np.all(np.isnan(h)):
        raise ValueError("no finite action entropy to select from")
    if np.any(np.isinf(h)):
        raise ValueError("action entropy must be finite (or NaN for an action left out)")
    lo = np.nanmin(h)
    with np.errstate(invalid="ignore"):
        return np.flatnonzero(h <= lo + SELECT_RTOL * max(1.0, abs(lo)))


def select_action(h) -> int:
    """u*: the lowest index among the actions within :data:`SELECT_RTOL` of the minimum H(u).

    NaN entries are never selected; all-NaN (or empty) raises ValueError.
    """
    return int(tied_actions(h)[0])


def entropy_fast(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """H(u) of Fig. 1 (exact phi at x_i(u)) for every action: the compiled kernel
    (:func:`repro.active.kernel.entropy_exact`), equal to the literal Fig. 1 to rounding."""
    return entropy_exact(model, particles, weights, shifts)
