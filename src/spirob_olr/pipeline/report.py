"""Markdown report generated from the metrics, with the paper's numbers beside ours."""

from __future__ import annotations

from typing import Any, Mapping, Optional

from scipy.stats import binomtest

from ..actuation import PARAM_LAYOUT

__all__ = ["PAPER", "PAPER_TABLE_II", "START_LABELS", "TRIALS", "grasp_report", "throw_report", "spread_section"]

GROUPS = tuple(PARAM_LAYOUT)

PAPER = {
    "grasp_train": 84,
    "grasp_test": 500,
    "grasp_successes": 492,
    "grasp_success_rate": 0.984,
    "grasp_train_time_s": 41.3,
    "grasp_inference_time_s": 7.57,
    "median_rollouts_nn": 816,
    "median_rollouts_no_nn": 1184,
}


START_LABELS = {"mlp": "the NN prediction (the paper's MLP)", "nearest": "the nearest expert",
                "nearest_mirror": "the nearest expert or its mirror image", "neutral": "the neutral start"}
"""How the reports name each warm start (``model.start``) of refine_eval and the cost ablations."""
PLURAL_LABELS = {"nearest": "the {k} nearest experts", "nearest_mirror": "the {k} nearest experts or mirror images"}


def start_label(start: str, candidates: int = 1) -> str:
    """The name of warm start ``start`` proposing ``candidates`` starts (``model.start_candidates``)."""
    if candidates == 1:
        return START_LABELS[start]
    return PLURAL_LABELS[start].format(k=candidates) + " (CMA-ES's first batch)"


def _direct_text(refine: Mapping[str, Any], candidates: int) -> str:
    """How often the start alone succeeded; of several candidates, also the first (nearest) alone."""
    text = f"{refine['nn_direct_successes']}/{refine['n']}"
    if candidates > 1:
        text += (f" by any of its candidates (up to {candidates}: fewer where the task has fewer verified experts; "
                 f"{refine['nn_direct_first_successes']}/{refine['n']} by the first alone)")
    return text

TRIALS = {"throw135": 1, "throw45": 2, "throw90": 3}
"""The paper's pick-and-throw trial number of each throw setting."""

# Table II of the paper: setting -> method -> (successes, n, mean direction error deg or None,
# training time s, inference time s per condition)
PAPER_TABLE_II = {
    "grasp": {"cmaes": (492, 500, None, 41.3, 7.57), "de": (345, 500, None, 57.8, 9.3),
              "spsa": (250, 500, None, 79.7, 8.4), "turbo": (250, 500, None, 79.7, 8.4),
              "nelder_mead": (12, 500, None, 1661.0, 30.1)},
    "throw135": {"cmaes": (98, 100, 2.4, 45.5, 8.807), "de": (74, 100, 8.7, 63.6, 8.941),
                 "spsa": (43, 100, 14.3, 87.7, 8.951), "turbo": (47, 100, 23.4, 87.7, 10.078),
                 "nelder_mead": (16, 100, 36.0, 1827.1, 32.072)},
    "throw45": {"cmaes": (97, 100, 2.6, 45.5, 9.467), "de": (14, 100, 42.2, 63.6, 9.699),
                "spsa": (14, 100, 42.4, 87.7, 9.749), "turbo": (23, 100, 24.8, 87.7, 10.559),
                "nelder_mead": (8, 100, 42.7, 1827.1, 34.941)},
    "throw90": {"cmaes": (94, 100, 4.4, 45.5, 9.065), "de": (27, 100, 28.1, 63.6, 9.088),
                "spsa": (68, 100, 16.5, 87.7, 9.068), "turbo": (75, 100, 12.8, 87.7, 10.181),
                "nelder_mead": (23, 100, 24.6, 1827.1, 32.197)},
}


def _num(value: Optional[float], fmt: str = "{:.0f}") -> str:
    return "n/a" if value is None else fmt.format(value)


def _pct(value: Optional[float]) -> str:
    return "n/a" if value is None else f"{100 * value:.1f} %"


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success rate k / n (scipy's ``binomtest``); (0, 1) for n = 0."""
    if n <= 0:
        return 0.0, 1.0
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def _rate(k: int, n: int) -> str:
    """'k/n (p %, 95 % CI lo-hi %)': our success rates, with the Wilson interval their count allows."""
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} ({_pct(k / n if n else None)}; 95 % CI {100 * lo:.0f}-{100 * hi:.0f} %)"


NN_LABEL = "CMA-ES + NN (the paper's method: from the MLP's prediction)"


def _grasp_row(label: str, refine: Mapping[str, Any], timing: Mapping[str, Any], train_time) -> str:
    return (f"| {label} | {_rate(refine['successes'], refine['n'])} | {_num(train_time, '{:.1f} s')} "
            f"| {_num(timing.get('median_wall_time_s'), '{:.2f} s')} "
            f"| {_num(refine['median_evals_to_success'])} (90th pct {_num(refine['p90_evals_to_success'])}) |")


def grasp_report(profile: str, conditions: Mapping[str, Any], experts: Mapping[str, Any],
                 warmstart: Mapping[str, Any], refine: Mapping[str, Any], refine_nn: Mapping[str, Any],
                 timing: Mapping[str, Any], budgets: Mapping[str, int], verify_divisor: int, start: str,
                 start_candidates: int, timestep_s: float) -> str:
    """The whole-body grasping report (Table I, Table II(a): CMA-ES from our start and the paper's NN start).

    conditions: metrics/conditions.json; experts, refine, refine_nn: the grasp setting's
    metrics (refine_eval's and refine_nn's); timing: {"refine": ..., "refine_nn": ..., "warmstart": ...}
    wall-clock figures;
    budgets: {"expert": ..., "refine": ...} rollouts per condition;
    verify_divisor: success.verify_timestep_divisor; timestep_s: sim.timestep_s (s).
    """
    n, paper_rate = refine["n"], PAPER["grasp_success_rate"]
    med = refine_nn["median_evals_to_success"]
    train_time = timing.get("warmstart", {}).get("train_time_s")
    lines = [
        "# Whole-body grasping: optimize, learn, refine",
        "",
        f"Generated by the `report` stage from `metrics/` (profile **{profile}**); do not edit by hand.",
        "Rerun with `dvc repro`; a different profile with `dvc exp run -S profile=paper`.",
        "",
        "## Table I: data split",
        "",
        "| task | training (ours) | testing (ours) | training (paper) | testing (paper) |",
        "| --- | --- | --- | --- | --- |",
        f"| whole-body grasping | {conditions['settings']['grasp']['train']} positions "
        f"| {conditions['settings']['grasp']['test']} new positions "
        f"| {PAPER['grasp_train']} positions | {PAPER['grasp_test']} new positions |",
        "",
        f"Positions are sampled in the paper's workspace box where our robot can hold its body "
        f"({100 * conditions['reach_fraction_of_workspace']:.0f} % of the box; docs/decisions.md: "
        "conditions only where the robot reaches).",
        "",
        "## Table II(a): CMA-ES + NN (the paper's method) and CMA-ES from our default start, whole-body grasping",
        "",
        f"Both on all {n} test conditions, same budget and seeds; only the start differs.",
        "",
        "| | success | training time | inference time per condition | median rollouts to success |",
        "| --- | --- | --- | --- | --- |",
        _grasp_row(f"ours: {NN_LABEL}", refine_nn, timing.get("refine_nn", {}), train_time),
        _grasp_row(f"ours: CMA-ES from {start_label(start, start_candidates)}, `model.start`", refine,
                   timing.get("refine", {}), train_time),
        f"| paper: CMA-ES + NN | {PAPER['grasp_successes']}/{PAPER['grasp_test']} ({_pct(paper_rate)}) "
        f"| {PAPER['grasp_train_time_s']} s | {PAPER['grasp_inference_time_s']} s | {PAPER['median_rollouts_nn']} |",
        "",
        f"- The paper's NN start executed directly: {refine_nn['nn_direct_successes']}/{refine_nn['n']} "
        f"({_pct(refine_nn['nn_direct_success_rate'])}). The MLP keeps its best validation epoch "
        f"({_num(warmstart.get('best_epoch'))} of {_num(warmstart.get('epochs_run'))} run, early stopping: "
        "`model.early_stopping_patience`).",
        f"- The start ({start_label(start, start_candidates)}, `model.start`) executed directly, without "
        f"refinement: {_direct_text(refine, start_candidates)} "
        f"({_pct(refine['nn_direct_success_rate'])}); mean (best) cost {refine['nn_direct_mean_cost']:.3f} "
        f"(refined: {refine['refined_mean_best_cost']:.3f}).",
        f"- Experts (CMA-ES from the neutral start, at most {budgets['expert']} rollouts each): "
        f"{experts['successes']}/{experts['n']} kept solutions are verified successes; "
        f"{_num(warmstart.get('n_pairs_by_task', {}).get('grasp'))} grasp pairs train the warm start "
        "(`model.successes_only`).",
        f"- Refinement budget: {budgets['refine']} rollouts per test condition (the start counts as the "
        "first); stop at the first success.",
        f"- Warm-start validation error (unit-box MAE over all 24 parameters, one model for every setting): "
        f"{_num(warmstart.get('val_mae'), '{:.3f}')}. " + _joint_text(warmstart, "grasp"),
        "- Times are wall-clock on the machine that ran the pipeline (the paper's hardware is not stated).",
        "",
        "Warm-start validation error per parameter group (mean absolute error in unit-box coordinates, "
        "0 = exact; a uniformly random guess against a uniform target scores 1/3):",
        "",
        "| " + " | ".join(GROUPS) + " |",
        "| " + " | ".join("---" for _ in GROUPS) + " |",
        "| " + " | ".join(_num(warmstart.get(f"val_mae_{g}"), "{:.3f}") for g in GROUPS) + " |",
        "",
        "## Where and why our numbers differ from the paper",
        "",
        _difference_text(refine_nn["success_rate"], paper_rate, med, profile, n),
        "",
        "Modelling choices the paper does not specify, so our numbers are not expected to match exactly: "
        "robot dimensions and stiffness (a 0.46 m, 24-unit design from the public SpiRob design tool), "
        f"cable slack and stroke, the timestep ({timestep_s * 1e3:g} ms), the objective weights, the five phase "
        "functions of g(t), "
        "CMA-ES sigma0 and budgets, the MLP, and the grasp success test, which we make physical "
        "(enclosure plus retention under 0.1 N pushes from 8 directions) rather than a visual judgement. "
        "Our sweep term scores |A_wrap| (mirror symmetric) where the paper's is counter-clockwise. "
        "Test positions come from the part of the paper's box that our robot can grasp. "
        f"A success must also pass when the rollout is repeated at the timestep / {verify_divisor}, so that no "
        f"success is a numerical artefact of the {timestep_s * 1e3:g} ms step.",
    ]
    return "\n".join(lines) + "\n"


def _joint_text(warmstart: Mapping[str, Any], task: str) -> str:
    cmp = warmstart.get("joint_vs_separate", {})
    joint, separate = cmp.get(f"{task}_joint_mae"), cmp.get(f"{task}_separate_mae")
    if joint is None or separate is None:
        return ""
    better = "joint" if joint <= separate else "per-task"
    return (f"Held-out {task} MAE of the joint model {joint:.3f} vs a {task}-only model {separate:.3f} "
            f"({cmp.get(f'{task}_n_holdout')} held-out pairs; the {better} model predicts better). "
            "We keep the joint model, conditioned on xi = [P_o(0), tau, d_des, v_min] as in the paper; the "
            "refinement, not the prediction, decides success (see the NN-direct rate).")


_PAPER_SPEED_TEXT = (
    "Our release speeds are not tuned to the paper's: they are several times the paper's hardware speeds "
    "(0.56-0.96 m/s) because the paper's A_vel = v_min - |v_rel| keeps rewarding speed beyond v_min and our "
    "110 N servos can fling the light object hard; fast flings are also what makes throws sensitive to the "
    "timestep and to the hardware rate limit.")


def _hinge_text(margin: float) -> str:
    """Why our speed term is a hinge with reference (1 + ``margin``) v_min (``objective.speed_margin``)."""
    return (
        f"Our speed term is the hinge A_vel = max(0, {1 + margin:g} v_min - |v_rel|) (`objective.speed_hinge: true`, "
        f"`objective.speed_margin: {margin:g}`), not the paper's v_min - |v_rel|. With the paper's term every m/s "
        "above v_min lowers the cost by w_vel, so the optimizer trades release direction for speed; in our physics "
        "(strong cables, a light object) that gave 3-8 m/s releases (the paper's hardware: 0.56-0.96 m/s), "
        "timestep-sensitive flings and direction errors far above 5 deg. The hinge charges only a shortfall; its "
        "margin above v_min keeps releases off the edge that the success test's re-check at a finer timestep "
        "decides by noise (the test itself asks for v_min). `objective.speed_hinge=false` restores the paper's term.")


_ANGLE_TEXT = (
    " Our direction term scores the error by its angle, A_dir = (1 - s) + s 2 theta / pi "
    "(`objective.direction_angle: true`), not the paper's (1 - s) + s (1 - cos theta): 1 - cos is flat near "
    "zero, so the few degrees that decide the success test weighed almost nothing beside the enclosure term, "
    "and the lowest-cost release an expert keeps was often a near miss; `objective.direction_angle=false` "
    "restores the paper's term.")


def throw_report(profile: str, settings: Mapping[str, Mapping[str, Any]], conditions: Mapping[str, Any],
                 experts: Mapping[str, Mapping[str, Any]], warmstart: Mapping[str, Any],
                 refine: Mapping[str, Mapping[str, Any]], refine_nn: Mapping[str, Mapping[str, Any]],
                 timing: Mapping[str, Any], budgets: Mapping[str, int], verify_divisor: int, speed_hinge: bool,
                 speed_margin: float, direction_angle: bool, start: str, start_candidates: int) -> str:
    """The pick-and-throw report: Table II(b)-(d), CMA-ES from the paper's NN start and from ours, per setting.

    settings: name -> {"direction_deg", "v_min_mps"} of the throw settings run;
    experts, refine, refine_nn: name -> that setting's metrics (refine_eval's, refine_nn's); timing:
    {"refine": name -> timing, "refine_nn": name -> timing, "warmstart": ...}; budgets: {"expert": ..., "refine": ...};
    verify_divisor: success.verify_timestep_divisor; speed_hinge, speed_margin, direction_angle:
    the objective's settings of the same names.
    """
    train_time = timing.get("warmstart", {}).get("train_time_s")
    lines = [
        "# Pick-and-throw: optimize, learn, refine",
        "",
        f"Generated by the `report` stage from `metrics/` (profile **{profile}**); do not edit by hand.",
        "Release directions are measured in the x-z task plane from the +x axis (90 deg = straight ahead, "
        "along the robot's rest pose). Success: direction error < 5 deg and release speed >= v_min, the release "
        "being the last contact-to-separation transition.",
        "",
        "## Table I: data split (per throw setting)",
        "",
        "| setting | training (ours) | testing (ours) | training (paper) | testing (paper) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name in settings:
        c = conditions["settings"][name]
        lines.append(f"| {_setting_label(name, settings[name])} | {c['train']} | {c['test']} | 10 | 100 |")
    ours = f"CMA-ES from {start_label(start, start_candidates)}, `model.start`"
    lines += ["", "## Table II(b)-(d): CMA-ES + NN (the paper's method) and CMA-ES from our default start, "
              "pick-and-throw", "",
              "Both on every test condition, same budget and seeds; only the start differs.", "",
              "| trial | | success | mean direction error | mean release speed | training time "
              "| inference time per condition | median rollouts to success |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, spec in settings.items():
        paper = PAPER_TABLE_II.get(name, {}).get("cmaes")
        label = _setting_label(name, spec)
        for method, r, t in ((f"ours: {NN_LABEL}", refine_nn[name], timing.get("refine_nn", {}).get(name, {})),
                             (f"ours: {ours}", refine[name], timing.get("refine", {}).get(name, {}))):
            lines.append(
                f"| {label} | {method} | {_rate(r['successes'], r['n'])} "
                f"| {_num(r.get('mean_direction_error_deg'), '{:.1f} deg')} "
                f"| {_num(r.get('mean_release_speed_mps'), '{:.2f} m/s')} "
                f"(median {_num(r.get('median_release_speed_mps'), '{:.2f}')}; v_min {spec['v_min_mps']}; "
                f"median hold fraction {_num(r.get('median_hold_fraction'), '{:.2f}')}) "
                f"| {_num(train_time, '{:.1f} s')} | {_num(t.get('median_wall_time_s'), '{:.2f} s')} "
                f"| {_num(r['median_evals_to_success'])} |")
        if paper:
            lines.append(f"| {label} | paper: CMA-ES + NN | {paper[0]}/{paper[1]} ({_pct(paper[0] / paper[1])}) "
                         f"| {paper[2]} deg | n/a | {paper[3]} s | {paper[4]} s | n/a |")
    lines += ["", "Notes:", ""]
    for name in settings:
        r, e = refine[name], experts[name]
        lines.append(f"- {name}: the NN start executed directly {refine_nn[name]['nn_direct_successes']}/"
                     f"{refine_nn[name]['n']}; our start {_direct_text(r, start_candidates)}; "
                     f"{r.get('n_released', 0)}/{r['n']} kept solutions release the object; experts "
                     f"{e['successes']}/{e['n']} kept solutions succeed.")
    lines += [
        f"- Budgets: experts at most {budgets['expert']} rollouts from the neutral start, refinement "
        f"{budgets['refine']} rollouts from {start_label(start, start_candidates)} (`model.start`, which counts "
        "as the first rollouts), "
        "stop at the first "
        "success. Direction error and speed are those of the kept solution (first success, else the best "
        "found), averaged over the trials with a release.",
        "- One warm-start model serves grasps and throws (xi carries tau, d_des and v_min). "
        + _joint_text(warmstart, "throw"),
        "",
        "## Where and why our numbers differ from the paper",
        "",
        "The paper's robot, cable model, timestep, cost weights and budgets are not fully specified; ours are "
        "stated in `conf/`. " + _MOTOR_TEXT + (_hinge_text(speed_margin) if speed_hinge else _PAPER_SPEED_TEXT)
        + (_ANGLE_TEXT if direction_angle else "")
        + f" Every success must also pass at the timestep / {verify_divisor}. " + ("" if profile == "paper" else
                                 f"This is the `{profile}` profile: few training and test conditions per "
                                 "direction, so each rate has a wide confidence interval."),
    ]
    return "\n".join(lines) + "\n"


_MOTOR_TEXT = ("Our tendon motors are simulated inside every rollout as the paper's hardware has them (100 Hz "
               "hold, cables at most 80 mm/s, `actuation.motor`); the paper's simulation had no such limit and "
               "stretched its commands in time at export. Our throws must therefore reach v_min at the motors' "
               "speed, which not every search does within the budget; what they find transfers to the executed "
               "file unchanged (reports/hardware.md). ")


def _setting_label(name: str, spec: Mapping[str, Any]) -> str:
    trial = TRIALS.get(name)
    head = f"trial {trial}: " if trial else ""
    return f"{head}{spec['direction_deg']:.0f} deg"


def _difference_text(rate: float, paper_rate: float, median: Optional[float], profile: str, n: int) -> str:
    parts = []
    gap = 100 * (rate - paper_rate)
    if abs(gap) < 1.0:
        parts.append(f"Our success rate matches the paper's within one point ({gap:+.1f} points).")
    else:
        parts.append(f"Our success rate is {gap:+.1f} points from the paper's.")
    if median is not None:
        ratio = median / PAPER["median_rollouts_nn"]
        parts.append(f"Our median rollouts to success are {ratio:.2f} x the paper's 816.")
    if profile != "paper":
        parts.append(f"This is the `{profile}` profile ({n} test conditions, fewer experts than the paper's 84): "
                     "the warm start is trained on less data and the rate has a wide confidence interval.")
    return " ".join(parts)


METHOD_LABELS = {"mlp_cmaes": "CMA-ES + NN (the paper's method)", "de": "DE + NN", "spsa": "SPSA + NN",
                 "turbo": "TuRBO-1 + NN", "nelder_mead": "Nelder-Mead + NN",
                 "ws_cmaes": "WS-CMA-ES (experts as source)",
                 "nearest_cmaes": "CMA-ES + nearest expert"}
PAPER_TABLE_III = {"mlp_start": (492, 500, 41.3), "no_wrap": (214, 500, 93.0), "no_gap": (310, 500, 64.5),
                   "no_nn": (393, 500, 73.7)}
ABLATION_LABELS = {"mlp_start": "CMA-ES + NN (the paper's proposed method)", "no_wrap": "without A_wrap",
                   "no_gap": "without A_gap", "no_nn": "without NN (random start)",
                   "nearest_start": "CMA-ES + nearest expert",
                   "nearest_mirror_start": "CMA-ES + nearest expert or its mirror image"}


COST_ABLATIONS = ("no_wrap", "no_gap")  # they change the cost and keep the start profile.ablations.cost_start


def _proposed_label(start: str, candidates: int) -> str:
    return f"CMA-ES from {start_label(start, candidates).removeprefix('the ')} (ours, `model.start`)"


def comparisons_report(profile: str, table2: Mapping[str, Mapping[str, Mapping[str, Any]]],
                       table3: Mapping[str, Mapping[str, Any]], budgets: Mapping[str, int],
                       train_time_s: Optional[float], start: str, start_candidates: int, cost_start: str) -> str:
    """Tables II (every refiner, per setting) and III (grasp ablations), ours beside the paper's.

    table2: setting -> method -> {**refine_summary, **timing_summary} on the
    same first test conditions (the "cmaes" entry is refine_eval's run on
    them); table3: "cmaes" and each ablation name -> the same summaries;
    budgets: setting -> rollouts per condition; start: refine_eval's warm start (``model.start``);
    cost_start: that of the cost ablations (``profile.ablations.cost_start``).
    """
    lines = [
        "# Refiner baselines and ablations",
        "",
        f"Generated by the `report` stage (profile **{profile}**); do not edit by hand. Our refinement starts "
        f"from {start_label(start, start_candidates)} (`model.start`), the cost ablations from "
        f"{START_LABELS[cost_start]} "
        "(`profile.ablations.cost_start`); the baselines start, as in the paper, "
        "from the NN prediction (nearest expert for `CMA-ES + nearest expert`). All have the same budget, counted "
        "the same way (the start is rollout 1), the same initial scale (sigma0 in unit-box coordinates) and "
        "paired seeds, on the same test conditions. Inference time = median wall time per condition on this "
        "machine; training time is the warm-start model's (shared by every method).",
        "",
        "## Table II: success by refiner",
    ]
    for setting, methods in table2.items():
        is_throw = setting in TRIALS
        head = f"Trial {TRIALS[setting]} ({setting})" if is_throw else "whole-body grasping"
        lines += ["", f"### {head}: {next(iter(methods.values()))['n']} test conditions, "
                      f"budget {budgets[setting]} rollouts", "",
                  "| method | success | " + ("mean direction error | " if is_throw else "")
                  + "median rollouts to success | inference time | paper: success | "
                  + ("paper: direction error | " if is_throw else "") + "paper: inference time |",
                  "| --- " * (8 if is_throw else 6) + "|"]
        for method, m in methods.items():
            paper = PAPER_TABLE_II.get(setting, {}).get("cmaes" if method == "mlp_cmaes" else method)
            label = (_proposed_label(start, start_candidates) if method == "cmaes"
                     else METHOD_LABELS.get(method, method))
            ours = [label, _rate(m['successes'], m['n'])]
            if is_throw:
                ours.append(_num(m.get("mean_direction_error_deg"), "{:.1f} deg"))
            ours += [_num(m.get("median_evals_to_success")), _num(m.get("median_wall_time_s"), "{:.1f} s")]
            if paper:
                ours.append(f"{paper[0]}/{paper[1]} ({_pct(paper[0] / paper[1])})")
                if is_throw:
                    ours.append(f"{paper[2]} deg")
                ours.append(f"{paper[4]} s")
            else:
                ours += ["not in the paper"] + (["-"] if is_throw else []) + ["-"]
            lines.append("| " + " | ".join(ours) + " |")
    lines += ["", f"Warm-start training time (ours): {_num(train_time_s, '{:.1f} s')}; the paper's per-method "
              "training times include its expert generation, which is not comparable.", "",
              "## Table III: ablations (whole-body grasping)", ""]
    if table3:
        n = next(iter(table3.values()))["n"]
        lines += [f"{n} grasp test conditions, budget {budgets.get('grasp')} rollouts.", "",
                  "| configuration | success | computation time per condition | median rollouts to success "
                  "| paper: success | paper: computation time |", "| --- | --- | --- | --- | --- | --- |"]
        for name, m in table3.items():
            paper = PAPER_TABLE_III.get(name)
            label = _proposed_label(start, start_candidates) if name == "cmaes" else ABLATION_LABELS.get(name, name)
            if name in COST_ABLATIONS:
                label += f", from {START_LABELS[cost_start].removeprefix('the ')}"
            lines.append(f"| {label} | {_rate(m['successes'], m['n'])} "
                         f"| {_num(m.get('median_wall_time_s'), '{:.1f} s')} "
                         f"| {_num(m.get('median_evals_to_success'))} "
                         + (f"| {paper[0]}/{paper[1]} ({_pct(paper[0] / paper[1])}) | {paper[2]} s |" if paper
                            else "| not in the paper | - |"))
        lines += ["", f"Paper: median rollouts with NN {PAPER['median_rollouts_nn']}, without NN "
                      f"{PAPER['median_rollouts_no_nn']}."]
    else:
        lines.append("No ablation ran in this profile.")
    lines += ["", "## Where and why our numbers differ from the paper", "",
              "Our CMA-ES settings, budgets and cost weights are ours (stated in `conf/`), and each baseline uses "
              "its library's standard settings with the common scale; the paper does not give its baselines' "
              "settings. " + ("" if profile == "paper" else
                              f"The `{profile}` profile compares on a handful of conditions per setting: a "
                              "difference of one or two successes is within noise.")]
    return "\n".join(lines) + "\n"


def _moved(before, after, fmt: str = "{:.0f}") -> str:
    if before is None or after is None:
        return "n/a"
    old, new = fmt.format(before), fmt.format(after)
    return old if old == new else f"{old} -> {new}"


def spread_section(reproducibility: Optional[Mapping[str, Any]], settings: list[str]) -> str:
    """How far the headline figures of ``settings`` move on another CPU: the latest
    ``benchmarks/reproducibility.py`` report (its JSON), or a note that none was measured.

    The searches branch on floating-point round-off, so the same code, config and seed can end elsewhere on
    another machine; the benchmark re-runs a sample of committed records and replaces them in the set.
    """
    lines = ["", "## How much these numbers move on another CPU", ""]
    if not reproducibility:
        return "\n".join(lines + ["Not measured: run `python benchmarks/reproducibility.py`.", ""])
    machine = reproducibility.get("machine", {})
    lines += [
        f"`benchmarks/reproducibility.py` (reports/benchmarks/reproducibility.md, run "
        f"{reproducibility['run_at_utc']} UTC) re-ran a seeded sample of the records of commit "
        f"{reproducibility['records_commit']} on {machine.get('cpu_model', 'another CPU')} "
        f"({machine.get('widest_simd', '?')}); the records' own machine: "
        f"{reproducibility.get('records_machine') or 'not recorded'}. Each figure is the set's as committed -> "
        "with the re-runs in place of the sampled records (one value: unchanged). The records above may be newer "
        "than that sample: the spread measures how far round-off moves the method, not these exact records.",
        "", "| setting | records re-run | bit-identical | verdicts flipped | successes | mean direction error |",
        "| --- | --- | --- | --- | --- | --- |"]
    for row in reproducibility.get("rows", []):
        if row["setting"] not in settings:
            continue
        refine = reproducibility["settings"][row["setting"]]["refine"]
        before, after = refine["set_committed"], refine["set_with_reruns"]
        direction = _moved(before.get("mean_direction_error_deg"), after.get("mean_direction_error_deg"),
                           "{:.2f} deg")
        lines.append(f"| {row['setting']} | {row['sampled']} | {row['bit-identical']} | {row['flips']} "
                     f"| {_moved(before['successes'], after['successes'])} | {direction} |")
    return "\n".join(lines + [""])
