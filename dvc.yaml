# The pipeline. Parameters come from params.yaml, which is composed from conf/
# (`dvc exp run` composes it; `dvc repro` reads the committed file).
# Per-condition stages checkpoint one JSON per condition (persist: true), so
# a killed `dvc repro` resumes where it stopped. Code deps list the modules a
# stage's results depend on (not the whole package), so editing figures, the
# CLI or the report does not recompute the experts. The per-condition stages do
# not list `parallel` (workers, threads, backend): it cannot change a result.
# Every output is `cache: false`: the records, models and reports are
# committed to git, so a clone holds everything behind a table (`dvc status`
# is clean on a fresh clone of main).
stages:
  build_model:
    cmd: python stages/build_model.py
    deps: [stages/build_model.py, stages/common.py, src/spirob_olr/robot]
    params: [robot, object, sim]
    outs:
      - data/robot/spirob.xml: {cache: false}
      - data/robot/units.json: {cache: false}

  physics_check:
    cmd: python stages/physics_check.py
    deps: [stages/physics_check.py, stages/common.py, src/spirob_olr/robot, src/spirob_olr/sim,
           src/spirob_olr/pipeline/physics.py]
    params: [robot, object, sim, horizon_s]
    metrics:
      - metrics/physics.json: {cache: false}
    outs:
      - plots/physics_probe_grasp.png: {cache: false}

  sample_conditions:
    cmd: python stages/sample_conditions.py
    deps: [stages/sample_conditions.py, stages/common.py, src/spirob_olr/conditions.py, src/spirob_olr/robot, src/spirob_olr/sim,
           src/spirob_olr/pipeline/sampling.py, src/spirob_olr/pipeline/settings.py, src/spirob_olr/viz/workspace.py]
    params: [robot, object, sim, workspace, settings, profile.settings, profile.grasp, profile.throw]
    outs:
      - data/conditions: {cache: false}
    metrics:
      - metrics/conditions.json: {cache: false}

  # one entry per setting of the profile (grasp, throw135, throw45, throw90):
  # `dvc repro generate_experts@throw90` runs one
  generate_experts:
    foreach: ${profile.settings}
    do:
      cmd: python stages/generate_experts.py ${item}
      deps:
        - stages/generate_experts.py
        - stages/common.py
        - data/conditions/${item}/train.json
        - src/spirob_olr/pipeline/experts.py
        - src/spirob_olr/robot
        - src/spirob_olr/sim
        - src/spirob_olr/actuation.py
        - src/spirob_olr/objectives.py
        - src/spirob_olr/success.py
        - src/spirob_olr/problem.py
        - src/spirob_olr/conditions.py
        - src/spirob_olr/optim
        - src/spirob_olr/config.py
        - src/spirob_olr/pipeline/jobs.py
        - src/spirob_olr/pipeline/parallel.py
        - src/spirob_olr/jsonio.py
        - src/spirob_olr/errors.py
        - src/spirob_olr/pipeline/settings.py
      params:
        - robot
        - object
        - sim
        - objective
        - success
        - actuation
        - optimizer
        - refiners
        - horizon_s
        - seed
        - settings.${item}
        - profile.grasp
        - profile.throw
        - profile.expert_stop_on_success
      outs:
        - data/experts/${item}: {persist: true, cache: false}
      metrics:
        - metrics/experts/${item}.json: {cache: false}
        - metrics/timing/experts/${item}.json: {cache: false}

  train_warmstart:
    cmd: python stages/train_warmstart.py
    deps: [stages/train_warmstart.py, stages/common.py, data/experts, src/spirob_olr/learn, src/spirob_olr/pipeline/experts.py,
           src/spirob_olr/pipeline/warmstart.py]
    params: [model, actuation, profile.settings]
    outs:
      - models/warmstart: {cache: false}
      - metrics/warmstart_history.json: {cache: false}
    metrics:
      - metrics/warmstart.json: {cache: false}
      - metrics/timing/warmstart.json: {cache: false}

  refine_eval:
    foreach: ${profile.settings}
    do:
      cmd: python stages/refine_eval.py ${item}
      deps:
        - stages/refine_eval.py
        - stages/common.py
        - data/conditions/${item}/test.json
        - models/warmstart
        - src/spirob_olr/learn
        - src/spirob_olr/pipeline/warmstart.py
        - src/spirob_olr/pipeline/refine.py
        - src/spirob_olr/robot
        - src/spirob_olr/sim
        - src/spirob_olr/actuation.py
        - src/spirob_olr/objectives.py
        - src/spirob_olr/success.py
        - src/spirob_olr/problem.py
        - src/spirob_olr/conditions.py
        - src/spirob_olr/optim
        - src/spirob_olr/config.py
        - src/spirob_olr/pipeline/jobs.py
        - src/spirob_olr/pipeline/parallel.py
        - src/spirob_olr/jsonio.py
        - src/spirob_olr/errors.py
        - src/spirob_olr/pipeline/settings.py
      params:
        - robot
        - object
        - sim
        - objective
        - success
        - actuation
        - optimizer
        - refiners
        - horizon_s
        - seed
        - settings.${item}
        - profile.grasp
        - profile.throw
        - model.start
        - model.start_candidates
      outs:
        - results/refine_eval/${item}/cmaes: {persist: true, cache: false}
      metrics:
        - metrics/refine/${item}.json: {cache: false}
        - metrics/timing/refine/${item}.json: {cache: false}

  # Table II: the baselines from the same NN start, budget and initial scale as refine_eval
  # (`dvc repro refine_baseline@turbo-grasp` runs one)
  refine_baseline:
    matrix:
      method: ${profile.baselines.methods}
      setting: ${profile.baselines.settings}
    cmd: python stages/refine_baseline.py ${item.method} ${item.setting}
    deps:
      - stages/refine_baseline.py
      - stages/common.py
      - data/conditions/${item.setting}/test.json
      - data/experts
      - models/warmstart
      - src/spirob_olr/learn
      - src/spirob_olr/pipeline/warmstart.py
      - src/spirob_olr/pipeline/refine.py
      - src/spirob_olr/pipeline/comparisons.py
      - src/spirob_olr/robot
      - src/spirob_olr/sim
      - src/spirob_olr/actuation.py
      - src/spirob_olr/objectives.py
      - src/spirob_olr/success.py
      - src/spirob_olr/problem.py
      - src/spirob_olr/conditions.py
      - src/spirob_olr/optim
      - src/spirob_olr/config.py
      - src/spirob_olr/pipeline/jobs.py
      - src/spirob_olr/pipeline/parallel.py
      - src/spirob_olr/jsonio.py
      - src/spirob_olr/errors.py
      - src/spirob_olr/pipeline/settings.py
    params:
      - robot
      - object
      - sim
      - objective
      - success
      - actuation
      - optimizer
      - refiners
      - horizon_s
      - seed
      - profile.grasp
      - profile.throw
      - settings.${item.setting}
      - profile.baselines
    outs:
      - results/refine_eval/${item.setting}/${item.method}: {persist: true, cache: false}
    metrics:
      - metrics/baselines/${item.setting}/${item.method}.json: {cache: false}
      - metrics/timing/baselines/${item.setting}/${item.method}.json: {cache: false}

  # Table III: grasp ablations (without A_wrap, without A_gap, without the NN start)
  ablation:
    foreach: ${profile.ablations.names}
    do:
      cmd: python stages/ablation.py ${item}
      deps:
        - stages/ablation.py
        - stages/common.py
        - data/conditions/grasp/test.json
        - models/warmstart
        - src/spirob_olr/learn
        - src/spirob_olr/pipeline/warmstart.py
        - src/spirob_olr/pipeline/refine.py
        - src/spirob_olr/pipeline/comparisons.py
        - src/spirob_olr/robot
        - src/spirob_olr/sim
        - src/spirob_olr/actuation.py
        - src/spirob_olr/objectives.py
        - src/spirob_olr/success.py
        - src/spirob_olr/problem.py
        - src/spirob_olr/conditions.py
        - src/spirob_olr/optim
        - src/spirob_olr/config.py
        - src/spirob_olr/pipeline/jobs.py
        - src/spirob_olr/pipeline/parallel.py
        - src/spirob_olr/jsonio.py
        - src/spirob_olr/errors.py
        - src/spirob_olr/pipeline/settings.py
      params:
        - robot
        - object
        - sim
        - objective
        - success
        - actuation
        - optimizer
        - refiners
        - horizon_s
        - seed
        - profile.grasp
        - profile.throw
        - profile.ablations
      outs:
        - results/ablations/${item}: {persist: true, cache: false}
      metrics:
        - metrics/ablations/${item}.json: {cache: false}
        - metrics/timing/ablations/${item}.json: {cache: false}

  report:
    cmd: python stages/report.py
    deps: [stages/report.py, stages/common.py, src/spirob_olr/pipeline/report.py, src/spirob_olr/pipeline/figures.py,
           src/spirob_olr/viz,           src/spirob_olr/pipeline/provenance.py,
           metrics/conditions.json, metrics/experts, models/warmstart, metrics/warmstart_history.json,
           metrics/refine, metrics/baselines, metrics/ablations, data/conditions, results/refine_eval,
           results/ablations]
    params: [profile, settings, model.start, model.start_candidates, success.verify_timestep_divisor,
             objective.speed_hinge, objective.speed_margin, objective.direction_angle, sim.timestep_s]
    outs:
      - reports/grasp.md: {cache: false}
      - reports/comparisons.md: {cache: false}
      - reports/throw.md: {cache: false}
      - reports/figures: {cache: false}
      - plots/anytime: {cache: false}

  # the hardware protocol on the simulated twin (hardware=dynamixel drives real motors, see conf/hardware/)
  hardware_run:
    cmd: python stages/hardware_run.py
    deps:
      - stages/hardware_run.py
      - stages/hardware_obstacles.py
      - stages/common.py
      - src/spirob_olr/pipeline/provenance.py
      - results/refine_eval   # reads <setting>/cmaes; a setting the profile does not run is skipped
      - src/spirob_olr/hardware
      - src/spirob_olr/verdict.py
      - src/spirob_olr/viz/video.py
      - src/spirob_olr/robot
      - src/spirob_olr/sim
      - src/spirob_olr/actuation.py
      - src/spirob_olr/objectives.py
      - src/spirob_olr/success.py
      - src/spirob_olr/problem.py
      - src/spirob_olr/conditions.py
      - src/spirob_olr/optim
      - src/spirob_olr/config.py
      - src/spirob_olr/pipeline/jobs.py
      - src/spirob_olr/pipeline/parallel.py
      - src/spirob_olr/jsonio.py
      - src/spirob_olr/errors.py
    params: [hardware, robot, object, sim, objective, success, actuation, optimizer, refiners, horizon_s, seed, parallel,
             profile.settings]
    outs:
      - data/hardware/export: {cache: false}
      # persist: the obstacle re-refinements' records (obstacle/<condition_id>.json) survive a stopped run and
      # are reused; the stage deletes the trial folders and its JSON files itself before it starts
      - results/hardware: {persist: true, cache: false}
      - reports/hardware.md: {cache: false}
    metrics:
      - metrics/hardware.json: {cache: false}
      - metrics/timing/hardware.json: {cache: false}

# `dvc plots show` / `dvc plots diff`: warm-start training curves and anytime success curves
plots:
  - metrics/warmstart_history.json:
      x: epoch
      y: [train_loss, val_loss]
      title: warm-start training (unit-box MSE)
  - plots/anytime:
      x: evaluations
      y: success_rate
      title: success rate against rollouts
