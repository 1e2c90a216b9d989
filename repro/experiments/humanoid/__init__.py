"""Persistent visual localization of a humanoid (Martínez, Castelán, Arechavaleta).

``perception`` (part 1): scenes, PnP, directions, Table 1, the weight-selection approach.
``walking`` (part 2): the walking pattern generator, open-loop walks (H-F1) and Algorithm 1
against the centroid controller (H-F7, H-C1).
"""

from repro.experiments.humanoid.perception import *  # noqa: F403
from repro.experiments.humanoid.perception import ROUNDING, SIDES  # noqa: F401
from repro.experiments.humanoid.perception import __all__ as _perception_all
from repro.experiments.humanoid.walking import *  # noqa: F403
from repro.experiments.humanoid.walking import __all__ as _walking_all

__all__ = [*_perception_all, *_walking_all, "ROUNDING", "SIDES"]
