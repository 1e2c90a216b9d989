"""Porta, Terwijn and Kröse (2003): active appearance-based localization with a pan camera.

Configs carry the paper's parameters (sec. V); :func:`trial` runs one localization episode at
a test pose and returns one tidy row per processed image.  The notebook, the CLI
(``python -m repro run porta``, ``python -m repro item P-C1``) and the tests call these.

Pipeline
--------
1. Training set: the robot stands at each point of a 2 x 8 grid (0.75 m apart) facing +x and
   the camera pans to 22 orientations over [-154, 154] deg: 352 images (64 x 48 grey).
2. PCA (5 features) and the J = 10 nearest-neighbour sensor model (eq. 5).
3. Test: the robot stands at a pose off the grid; objects on the desk have been moved.  The
   camera state x = (x, y, theta_camera) is tracked by an auxiliary particle filter (150
   particles, uniform p(x_0)); after each image the next pan is chosen by a policy: minimum
   expected entropy (Fig. 1), a random pan, or a fixed pan sequence.  Action selection runs
   only while the particle variance exceeds a threshold (sec. IV-B); otherwise the camera
   stays and no new image is needed.

Modules, one job each: :mod:`.config` (the config), :mod:`.scene` (room, training set,
appearance model, test images), :mod:`.episode` (the filter loop of one run), :mod:`.trials`
(the sweeps over seeds, memoised), :mod:`.analysis` (what the items read off the runs),
:mod:`.cost` (P-C2's measurements) and :mod:`.items` (one function per item, the registry).
Everything other code uses is importable from this package.
"""

from __future__ import annotations

from repro.experiments.porta.analysis import (
    bandwidths,
    collapse_summary,
    desk_view_differences,
    error_summary,
    features_for_variance,
    final_states,
    image_medians,
    median_run,
    offset_of,
    offset_sweep,
    paired_difference,
    per_run,
    run_snapshots,
    shape_holds,
    success_after,
    success_summary,
    test_vs_training,
)
from repro.experiments.porta.config import (
    POLICIES,
    PROPOSALS,
    ROOMS,
    PortaConfig,
    default_config,
    with_policy,
)
from repro.experiments.porta.cost import (
    cost_measurements,
    cost_summary,
    dense_belief,
    fast_literal_equality,
    first_belief,
)
from repro.experiments.porta.episode import _choose, pan_shifts, run_episode, trial
from repro.experiments.porta.scene import (
    ROOT,
    Appearance,
    _appearance,
    _data_key,
    _eye,
    _grid,
    _pixels,
    _spec,
    _test_images,
    _training_set,
    appearance,
    camera,
    closest_grid_position,
    closest_training_pose,
    config_space,
    make_world,
    pans,
    room_spec,
    test_images,
    test_robot_pose,
    training_set,
)
from repro.experiments.porta.trials import (
    merged_choices,
    merged_decisions,
    policy_runs,
    run_policies,
    sweep,
)

__all__ = [
    "PortaConfig", "default_config", "trial", "run_episode", "training_set", "appearance",
    "test_images", "closest_grid_position", "POLICIES", "desk_view_differences", "final_states",
    "median_run", "merged_choices", "Appearance", "bandwidths", "camera", "config_space",
    "error_summary", "make_world", "merged_decisions", "pan_shifts", "pans",
    "per_run", "policy_runs", "run_policies", "run_snapshots", "success_after",
    "success_summary", "test_robot_pose", "test_vs_training", "with_policy", "ROOT",
    "_appearance", "_choose", "_data_key", "_eye", "_grid", "_pixels", "_spec", "_test_images",
    "_training_set", "cost_measurements", "cost_summary", "dense_belief",
    "fast_literal_equality", "first_belief", "PROPOSALS", "ROOMS", "collapse_summary",
    "features_for_variance", "image_medians", "offset_of", "offset_sweep", "paired_difference",
    "shape_holds", "closest_training_pose", "room_spec", "sweep",
]

TRIALS = {"trial": trial}  # the command line's trials (repro.experiments.EXPERIMENTS)
