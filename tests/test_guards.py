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
    "M": {
        "M-C1:accuracy_std", "M-C1:n_same_node", "M-C1:n_seeds", "M-C1:n_skipped", "M-C1:n_stops",
        "M-C1:pooled", "M-F12/F13:error0_step0_known", "M-F12/F13:k_recover",
        "M-F12/F13:max_episode", "M-F12/F13:min_lost_len", "M-F12/F13:mm_max_episode",
        "M-F12/F13:mm_n_decided", "M-F12/F13:mm_n_recovered", "M-F12/F13:mm_same_mode_late",
        "M-F12/F13:n_censored", "M-F12/F13:n_decided", "M-F12/F13:n_lost_runs",
        "M-F12/F13:n_recovered", "M-F12/F13:n_seeds_known", "M-F2:n_agree", "M-F2:n_corridor",
        "M-F2:n_junction", "M-F2:n_room", "M-F5/F6:door_exact_in_view", "M-F5/F6:door_over",
        "M-F5/F6:door_under", "M-F5/F6:fig5_doors", "M-F5/F6:fig5_doors_in_view",
        "M-F5/F6:fig5_doors_resolved", "M-F5/F6:fig5_lights", "M-F5/F6:fig5_lights_in_view",
        "M-F5/F6:fig5_lights_resolved", "M-F5/F6:light_exact_in_view", "M-F5/F6:light_over",
        "M-F5/F6:light_under", "M-F5/F6:n_renders", "M-F7:median_accuracy", "M-F7:typ_trial",
        "M-F9/F10:abl_convergence_median", "M-F9/F10:abl_exp_entropy_step2",
        "M-F9/F10:abl_first_below1", "M-F9/F10:convergence_median", "M-F9/F10:exp_entropy_step2",
        "M-F9/F10:late_error0", "M-F9/F10:lost_mean", "M-F9/F10:mm_converged_fraction",
        "M-F9/F10:mm_convergence_median", "M-F9/F10:mm_entropy_step0", "M-F9/F10:mm_entropy_step2",
        "M-F9/F10:mm_exp_entropy_step2", "M-F9/F10:mm_forward", "M-F9/F10:mm_late_error0",
        "M-F9/F10:mm_lost_mean", "M-F9/F10:mm_turn", "M-F9/F10:n_seeds",
        "M-F9/F10:n_states_90_step2", "M-SM:alpha", "M-SM:n_renders", "M-T1:forward",
        "M-T1:n_states", "M-T1:nnz_F", "M-T1:turn",
    },
    "K": {
        "K-C1:median_rel_change_train", "K-C1:n_seeds", "K-C1:ratio_unchanged_q10",
        "K-C1:ratio_unchanged_q5", "K-C1:risk_pca_q5", "K-C1:risk_sup_q5", "K-F1:spacing",
        "K-F2:max_rel_gain_loo", "K-F2:n_seeds_f2", "K-F2:test_pca_q1", "K-F2:test_sup_q1",
        "K-F3:h_best_q1", "K-F3:h_best_q10", "K-F3:h_max", "K-F3:h_min", "K-F3:n_q",
        "K-F3:test_h_ratio_q5", "K-M2:markov_frac_sup_better", "K-M2:markov_q",
        "K-M2:motion_sigma0", "K-M2:motion_sigma_per_m", "K-M2:n_moved", "K-M2:n_seeds_markov",
        "K-M2:n_steps",
    },
    "P": {
        "P-C1:bandwidth_h", "P-C1:bandwidth_h_before_fix", "P-C1:diag_1500_particles_snapped",
        "P-C1:diag_desk_unchanged", "P-C1:diag_on_grid_1500_particles_snapped",
        "P-C1:diag_on_grid_150_particles", "P-C1:distinct_after_img1_median", "P-C1:n_many",
        "P-C1:success_entropy_merged_many", "P-C2:exact_150_ms", "P-C2:exponent_I_snapped",
        "P-C2:kernel_150_ms", "P-C2:kernel_5000_ms", "P-C2:limit_150_ms", "P-C2:limit_5000_ms",
        "P-C2:literal_s", "P-C2:sizes_I", "P-C2:sizes_J", "P-C2:snapped_150_ms",
        "P-F2:change_desk", "P-F2:change_other_median", "P-F2:n_views", "P-F2:offset_cm",
        "P-F2:pans_changed", "P-F2:to_train_desk", "P-F2:to_train_other_median",
        "P-F3:bandwidth_h", "P-F3:bandwidth_h_before_fix", "P-F3:best_error_cm_entropy_many",
        "P-F3:best_image_entropy_many", "P-F3:error_img2_cm_entropy_1500",
        "P-F3:error_img4_cm_entropy_merged_many", "P-F3:error_img8_cm_entropy_1500",
        "P-F3:error_img8_cm_entropy_many", "P-F3:merged_decisions", "P-F3:n_many",
        "P-F4:collapse_var_m2", "P-F4:frac_several_at_start", "P-F4:median_collapsed",
        "P-F4:median_correct", "P-F4:median_final_error_cm", "P-F4:median_final_spread_m2",
        "P-F4:median_first_spread_m2", "P-F4:median_test", "P-F4:n_runs",
    },
    "T": {
        "T-A1:blocker_runs_gave_up", "T-A1:n_runs_blocker", "T-A1:n_runs_passers",
        "T-A1:passers_in_area_total", "T-A2:contact_events_robot_toward_total",
        "T-A2:contact_events_total", "T-A2:contact_events_toward_out_of_view_total",
        "T-A2:contact_events_toward_rav_empty_total", "T-A2:guide_given_up_total",
        "T-A2:guide_losses_total", "T-A2:median_guide_on_true_frac", "T-A2:n_cycles_run",
        "T-A2:n_cycles_total", "T-A2:n_seeds", "T-A2:rav_empty_cycles_total",
        "T-A2:reacquisitions_total", "T-A2:reacquisitions_wrong_total", "T-A2:runs_followed",
        "T-A2:runs_with_contact", "T-C1:median_d_mota_15hz", "T-C1:median_d_num_switches_3hz",
        "T-C1:median_switch_reduction_15hz", "T-C1:mota_flow_1hz", "T-C1:mota_flow_3hz",
        "T-C1:mota_greedy_1hz", "T-C1:mota_greedy_3hz", "T-C1:mota_greedy_global_1hz",
        "T-C1:mota_greedy_global_3hz", "T-C1:n_seeds_15hz", "T-C1:n_seeds_1hz", "T-C1:n_seeds_3hz",
        "T-C1:num_switches_flow_3hz", "T-C1:num_switches_greedy_3hz",
        "T-C1:seeds_flow_more_switches_3hz", "T-C2:cycle_ms", "T-C2:cycle_objects",
        "T-C2:dense_limit", "T-C2:exp_flow_large", "T-C2:exp_flow_small", "T-C2:exp_networkx",
        "T-C2:networkx_ratio_500", "T-C2:objects_per_scan_3hz", "T-C3:merge_first_merged_cycle",
        "T-C3:merge_hint_cycles", "T-C3:shift_gate", "T-C3:shift_spacing", "T-F3:max_cycles",
        "T-F3:n_lost_other", "T-F3:n_runs", "T-F3:runs_text", "T-F4/setup:end_x",
        "T-F4/setup:end_y", "T-F4:pedestrians_seen", "T-F4:pedestrians_tracked",
        "T-F4:pillar_tracks", "T-F4:tracked_crossing", "T-F4:tracked_oblique",
        "T-F4:tracked_parallel", "T-F4:tracked_standing", "T-M1:n_cases",
    },
    "H": {
        "H-C1:pers_circle", "H-C1:pers_reach", "H-C1:pers_switch_frac", "H-F1:frac_right",
        "H-F1:localized_first", "H-F1:lost_std_first_m", "H-F1:lost_std_m", "H-F1:n_first",
        "H-F2:s2_start_l", "H-F3:dist_p_falls", "H-F3:n_poses", "H-F4:d_max", "H-F4:d_min",
        "H-F7:cent_outcomes", "H-F7:circle_centre", "H-F7:circle_max_time", "H-F7:circle_radius",
        "H-F7:lam", "H-F7:lam_theta", "H-F7:pers_outcomes", "H-F7:target", "H-F7:v_max",
        "H-M1:median_head_err_1px_deg", "H-M1:min_points", "H-M1:n_trials", "H-M1:sigma_px",
        "H-T1-sim:s1_best", "H-T1-sim:s1_e_l", "H-T1-sim:s1_e_m", "H-T1-sim:s1_e_r",
        "H-T1-sim:s1_p_l", "H-T1-sim:s1_p_m", "H-T1-sim:s1_p_r", "H-T1-sim:s2_best",
        "H-T1-sim:s2_e_l", "H-T1-sim:s2_e_m", "H-T1-sim:s2_e_r", "H-T1-sim:s2_p_l",
        "H-T1-sim:s2_p_m", "H-T1-sim:s2_p_r", "H-T1:not_following", "H-T1:t1_s1_winner",
        "H-T1:t1_s2_winner", "H-T1:winners_same", "H-WPG:N", "H-WPG:T", "H-WPG:n_qps",
        "H-WPG:n_steps", "H-WPG:preview_max_err_m", "H-WPG:v_ref",
    },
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
