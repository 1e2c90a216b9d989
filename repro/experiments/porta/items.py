"""Paper P: its reference, its notebook and the registry entry of every item.

One function per item ID, ``(config, n_seeds) -> results dict``, exactly what
``results/<ITEM>.json`` records; notebook 03, the robustness study and ``repro item`` call
them. ``config.policy`` is the policy *under test* (the paper's: the entropy policy; a negative
control puts the random one there) and ``config.proposal`` the filter whose numbers the
verdict reads; the other filter's numbers are recorded beside them (suffix ``_other``).
``n_seeds`` is the number of runs per test position and policy of the main sweep (root seed
:data:`MAIN_ROOT`); the deciding experiments (skipped with ``config.deciding`` false, as the
robustness study does) derive their counts from it:

* the ablations of :func:`ablation_configs` (one departure from the paper undone at a time,
  and all of ours at once), with the better of the two filters: ``n_seeds // 2`` runs per
  position (at least one);
* identical particles merged in H(u) (context): ``n_seeds``.

The sweeps are memoised per process (:mod:`repro.experiments.porta.trials`), so the items,
their controls and the notebook's figures share their runs.
"""

from __future__ import annotations

from dataclasses import replace

from repro.experiments.porta.analysis import (
    collapse_summary,
    features_for_variance,
    final_states,
    image_medians,
    median_run,
    offset_of,
    offset_sweep,
    paired_difference,
    success_after,
    test_vs_training,
)
from repro.experiments.porta.config import POLICIES, PROPOSALS, PortaConfig, default_config
from repro.experiments.porta.cost import cost_measurements, cost_summary
from repro.experiments.porta.scene import appearance
from repro.experiments.porta.trials import merged_decisions, policy_runs
from repro.registry import Control, Item, Paper

MAIN_ROOT = 1  # root seed of the main sweep
#: P-F2's offsets (cm) of the test pose from its closest training point (ours is added)
OFFSETS_CM = (0.0, 2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 20.0, 25.0, 30.0)
#: the ablations, in the order the rows name them
ABLATIONS = ("features", "room", "offset", "pans", "all")


def other_proposal(cfg: PortaConfig) -> str:
    """The filter that is not ``cfg.proposal``."""
    return next(p for p in PROPOSALS if p != cfg.proposal)


def n_ablation(n_seeds: int) -> int:
    """Runs per test position of each ablation: half the main sweep's, at least one."""
    return max(1, int(n_seeds) // 2)


def main_runs(cfg: PortaConfig, n_seeds: int, proposal: str | None = None,
              policies=None):
    """The main sweep of ``policies`` (default: the policy under test and
    :data:`~repro.experiments.porta.config.POLICIES`) with filter ``proposal`` (default
    ``cfg.proposal``)."""
    c = replace(cfg, proposal=proposal or cfg.proposal)
    pols = tuple(dict.fromkeys((cfg.policy, *POLICIES))) if policies is None else policies
    return policy_runs(c, n_seeds, root_seed=MAIN_ROOT, policies=pols)


def better_proposal(cfg: PortaConfig, n_seeds: int) -> str:
    """The filter whose entropy policy localises more runs after 3 movements (P-C1's
    criterion; a tie keeps ``cfg.proposal``): the one the ablations use."""
    ok = {p: float(success_after(main_runs(cfg, n_seeds, p, ("entropy",)), 3)["entropy"])
          for p in PROPOSALS}
    return max(PROPOSALS, key=lambda p: (ok[p], p == cfg.proposal))


def silverman_factor(n_particles: int, dim: int = 3) -> float:
    """Silverman's rule of thumb, (4 / (d + 2))^(1/(d+4)) I^(-1/(d+4)): the kernel width of a
    regularised particle filter in units of the spread of one cluster."""
    return (4.0 / (dim + 2)) ** (1.0 / (dim + 4)) * n_particles ** (-1.0 / (dim + 4))


def ablation_configs(cfg: PortaConfig, n_seeds: int) -> dict[str, PortaConfig]:
    """One config per ablation, all with the better filter (:func:`better_proposal`):

    * ``features``: as many PCA features as keep 70% of the variance (the paper's), not 5;
    * ``room``: the repeated posters, windows and bookshelf made distinct (``room="distinct"``);
    * ``offset``: the test poses on their closest training points (``test_offset_scale=0``);
    * ``pans``: the filter assumes a noisy pan, phi's widths times :func:`silverman_factor`
      (the paper: pans add no error);
    * ``all``: our own departures undone at once (features, room and offset; the pans stay
      noise-free as the paper states).
    """
    base = replace(cfg, proposal=better_proposal(cfg, n_seeds))
    f = silverman_factor(cfg.n_particles)
    distinct = replace(base, room="distinct")
    return {
        "features": replace(base, n_features=features_for_variance(base, 0.70)),
        "room": distinct,
        "offset": replace(base, test_offset_scale=0.0),
        "pans": replace(base, pan_sigma_xy=f * cfg.sigma_xy,
                        pan_sigma_deg=f * cfg.sigma_theta_deg),
        "all": replace(distinct, n_features=features_for_variance(distinct, 0.70),
                       test_offset_scale=0.0),
    }


def ablation_runs(cfg: PortaConfig, n_seeds: int, name: str, policies=("entropy",)):
    """The runs of ablation ``name`` (:func:`ablation_configs`)."""
    c = ablation_configs(cfg, n_seeds)[name]
    return policy_runs(c, n_ablation(n_seeds), root_seed=MAIN_ROOT, policies=policies)


def _tested_and_random(cfg: PortaConfig) -> tuple[str, ...]:
    return tuple(dict.fromkeys((cfg.policy, "random")))


def _shape_names(df, tested: str, suffix: str) -> dict:
    """Per-image medians of the tested policy and its paired difference from random after
    4 images, with ``suffix``."""
    out = image_medians(df, tested, suffix)
    m, se, _ = paired_difference(df, tested, "random", 4)
    out[f"minus_random_img4_cm{suffix}"], out[f"minus_random_img4_se{suffix}"] = m, se
    return out


# ------------------------------------------------------------------------------ items

def p_f2(cfg: PortaConfig, n_seeds: int = 1) -> dict:
    """P-F2: the test image against the image at the closest training point, per view, at
    test pose ``cfg.test_index`` and over the offset sweep (deterministic: noise-free test
    images; ``n_seeds`` is not used)."""
    out = test_vs_training(cfg)
    ours = offset_of(cfg)
    out["offset_test_cm"] = ours
    out.update(offset_sweep(cfg, sorted(set(OFFSETS_CM) | {ours})))
    return out


def p_f3(cfg: PortaConfig, n_seeds: int) -> dict:
    """P-F3: the median position error after each image, the policy under test against
    random pans (paired, after 4 images), with both filters and in the ablation of our
    departures; identical particles merged in H(u) as context."""
    t = cfg.policy
    df = main_runs(cfg, n_seeds)
    out = {"n_many": n_seeds, **_shape_names(df, t, "")}
    for p in POLICIES:
        out.update({k: v for k, v in image_medians(df, p, f"_{p}").items()
                    if k.startswith("median_cm")})
        out[f"mean_img4_cm_{p}"] = float(df[(df["policy"] == p)
                                            & (df["image"] == 4)]["error_cm"].mean())
    if not cfg.deciding:
        return out
    out.update(_shape_names(main_runs(cfg, n_seeds, other_proposal(cfg)), t, "_other"))
    out.update(_shape_names(ablation_runs(cfg, n_seeds, "all", _tested_and_random(cfg)), t,
                            "_ablated"))
    out["n_ablation"] = n_ablation(n_seeds)
    choices = merged_decisions(cfg, n_seeds, root_seed=MAIN_ROOT)
    merged = policy_runs(replace(cfg, merge_duplicates=True), n_seeds, root_seed=MAIN_ROOT,
                         policies=("entropy",))
    out.update(merged_same_choice=float(choices["same_choice"].mean()),
               merged_decisions=len(choices),
               median_img4_cm_merged=image_medians(merged, "entropy")["median_img4_cm"])
    return out


def p_f4(cfg: PortaConfig, n_seeds: int) -> dict:
    """P-F4: how often the runs of the policy under test go from several hypotheses to one,
    the correct one (or one near it), with both filters and in the ablation; the median run
    by final error."""
    t = cfg.policy
    df = main_runs(cfg, n_seeds, policies=(t,))
    runs = final_states(df, cfg.trigger_var)
    med = median_run(runs)
    out = {"n_runs": len(runs), "collapse_var_m2": cfg.trigger_var,
           **collapse_summary(df, t, cfg.trigger_var),
           "median_test": int(med["test"]) + 1, "median_seed": int(med["seed"]),
           "median_final_error_cm": float(med["final_error_cm"]),
           "median_first_spread_m2": float(med["first_spread_m2"]),
           "median_final_spread_m2": float(med["final_spread_m2"]),
           "median_collapsed": int(med["collapsed"]), "median_correct": int(med["correct"])}
    if not cfg.deciding:
        return out
    out.update(collapse_summary(main_runs(cfg, n_seeds, other_proposal(cfg), (t,)), t,
                                cfg.trigger_var, "_other"))
    out.update(collapse_summary(ablation_runs(cfg, n_seeds, "all", (t,)), t, cfg.trigger_var,
                                "_ablated"))
    out["n_ablation"] = n_ablation(n_seeds)
    return out


def p_c1(cfg: PortaConfig, n_seeds: int) -> dict:
    """P-C1: success ratio after 3 camera movements (the closest training point of the
    estimate is the truth's), per policy and filter; the ablations with the better filter."""
    t = cfg.policy
    df = main_runs(cfg, n_seeds)
    ok = success_after(df, 3)
    out = {"n_many": n_seeds, "success_many": float(ok[t]),
           **{f"success_{p}_many": float(ok[p]) for p in POLICIES}}
    four = df[(df["policy"] == t) & (df["image"] == 4)]
    out["within_75cm_many"] = float((four["error_cm"] < 75.0).mean())
    first = df[(df["policy"] == t) & (df["image"] == 1)]["n_distinct"]
    out["distinct_after_img1_median"] = float(first.median())
    out["variance_kept"] = appearance(cfg).pca.variance_kept(cfg.n_features)
    if not cfg.deciding:
        return out
    ok_o = success_after(main_runs(cfg, n_seeds, other_proposal(cfg)), 3)
    out["success_other"] = float(ok_o[t])
    out.update({f"success_{p}_other": float(ok_o[p]) for p in POLICIES})
    out["q70"] = features_for_variance(cfg, 0.70)
    out["better_is_default"] = int(better_proposal(cfg, n_seeds) == cfg.proposal)
    out["n_ablation"] = n_ablation(n_seeds)
    for name in ABLATIONS:
        d = ablation_runs(cfg, n_seeds, name)
        out[f"success_ablate_{name}"] = float(success_after(d, 3)["entropy"])
    merged = policy_runs(replace(cfg, merge_duplicates=True), n_seeds, root_seed=MAIN_ROOT,
                         policies=("entropy",))
    out["success_merged"] = float(success_after(merged, 3)["entropy"])
    return out


def p_c2(cfg: PortaConfig, n_seeds: int = 1) -> dict:
    """P-C2: the cost of evaluating all 22 actions (:mod:`repro.experiments.porta.cost`;
    ``n_seeds`` is not used).

    With ``cfg.variant == "snapped"`` (the negative control) the evaluation under test, whose
    growth the rule reads as ``exponent_*_literal``, is the snapped one: a reconstruction of
    Fig. 1 that looks eq. (5) up at the closest training point instead of summing over the J
    neighbours. Both are timed in the same run (one measurement, shared)."""
    c2 = cost_summary(cost_measurements(replace(cfg, variant="exact")))
    if cfg.variant == "snapped":
        c2 = {**c2, "exponent_I_literal": c2["exponent_I_snapped"],
              "exponent_J_literal": c2["exponent_J_snapped"]}
    return c2


# ------------------------------------------------------------------------------ registry

PAPER = Paper(
    letter="P",
    notebook="03_entropy_action_selection",
    short="Porta, Terwijn, Kröse: efficient entropy-based action selection",
    authors="Josep M. Porta, Bas Terwijn, Ben Kröse",
    title="Efficient Entropy-Based Action Selection for Appearance-Based Robot Localization",
    venue="Proceedings of the IEEE International Conference on Robotics and Automation (ICRA)",
    year=2003,
    from_text="authors, title, affiliation (University of Amsterdam)",
)

ITEMS = (
    Item(
        "P-F2", compute=p_f2, config=default_config, n_seeds=1, seconds=5,
        figure="P-F2_test_vs_training",
        caption=("Porta, Fig. 2: an image at a test position and the image at the closest training"
                 " point"),
        control=Control(config=lambda c: replace(c, desk_changed=False)),
    ),
    Item(
        "P-F3", compute=p_f3, config=default_config, n_seeds=100, seconds=45,
        figure="P-F3_error",
        caption=("Porta, Fig. 3: average error (and std) w.r.t. the correct position as new images"
                 " come in"),
        control=Control(config=lambda c: replace(c, policy="random")),
    ),
    Item(
        "P-F4", compute=p_f4, config=default_config, n_seeds=100, seconds=20,
        figure="P-F4_particles",
        caption=("Porta, Fig. 4: particles around several hypotheses, then around the single "
                 "correct one"),
        animation="P-F4_particles_pan.gif",
        control=Control(config=lambda c: replace(c, swap_images=True)),
    ),
    Item(
        "P-C1", compute=p_c1, config=default_config, n_seeds=100, seconds=50,
        figure="P-C1_success",
        caption="Porta, text: success ratio after 3 camera movements > 95%",
        control=Control(config=lambda c: replace(c, policy="static")),
    ),
    Item(
        "P-C2", compute=p_c2, config=default_config, n_seeds=1, seconds=30,
        figure="P-C2_timing",
        caption=("Porta, text: the cost of evaluating all 22 actions, $O(U I^2 J)$ literal and "
                 "$O(U I^2)$ snapped (< 0.2 s on a Pentium IV)"),
        control=Control(config=lambda c: replace(c, variant="snapped")),
    ),
)
