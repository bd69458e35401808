# The pipeline. Parameters come from params.yaml, which is composed from conf/
# (`dvc exp run` composes it; `dvc repro` reads the committed file).
# Per-condition stages checkpoint one JSON per condition, so a killed
# `dvc repro` resumes where it stopped. Every output is `persist: true`: DVC
# would otherwise delete a stage's outputs before running it, and a stop or a
# bad parameter then left the committed files deleted; each stage instead
# replaces its outputs atomically once its work is done (stages/common.py).
# Code deps list the modules a stage's results depend on (not the whole package), so editing figures, the
# CLI or the report does not recompute the experts. The per-condition stages do
# not list `parallel` (workers, threads, backend): it cannot change a result.
# Every output is `cache: false`: the records, models and reports are
# committed to git, so a clone holds everything behind a table (`dvc status`
# is clean on a fresh clone of main).
stages:
  build_model:
    cmd: python stages/build_model.py
    deps: [stages/build_model.py, stages/common.py, src/spirob_olr/robot]
    params: [robot, object, sim, actuation.motor]
    outs:
      - data/robot/spirob.xml: {persist: true, cache: false}
      - data/robot/units.json: {persist: true, cache: false}

  physics_check:
    cmd: python stages/physics_check.py
    deps: [stages/physics_check.py, stages/common.py, src/spirob_olr/robot, src/spirob_olr/sim,
           src/spirob_olr/pipeline/physics.py]
    params: [robot, object, sim, actuation.motor, horizon_s]
    metrics:
      - metrics/physics.json: {persist: true, cache: false}
    outs:
      - plots/physics_probe_grasp.png: {persist: true, cache: false}
      - reports/physics.md: {persist: true, cache: false}

  sample_conditions:
    cmd: python stages/sample_conditions.py
    deps: [stages/sample_conditions.py, stages/common.py, src/spirob_olr/conditions.py, src/spirob_olr/robot, src/spirob_olr/sim,
           src/spirob_olr/pipeline/sampling.py, src/spirob_olr/pipeline/settings.py, src/spirob_olr/viz/workspace.py]
    params: [robot, object, sim, actuation.motor, workspace, settings, profile.settings, profile.grasp, profile.throw]
    outs:
      - data/conditions: {persist: true, cache: false}
    metrics:
      - metrics/conditions.json: {persist: true, cache: false}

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
        - metrics/experts/${item}.json: {persist: true, cache: false}
        - metrics/timing/experts/${item}.json: {persist: true, cache: false}

  train_warmstart:
    cmd: python stages/train_warmstart.py
    deps: [stages/train_warmstart.py, stages/common.py, data/experts, src/spirob_olr/learn, src/spirob_olr/pipeline/experts.py,
           src/spirob_olr/pipeline/warmstart.py]
    params: [model, actuation, profile.settings]
    outs:
      - models/warmstart: {persist: true, cache: false}
      - metrics/warmstart_history.json: {persist: true, cache: false}
    metrics:
      - metrics/warmstart.json: {persist: true, cache: false}
      - metrics/timing/warmstart.json: {persist: true, cache: false}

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
        - metrics/refine/${item}.json: {persist: true, cache: false}
        - metrics/timing/refine/${item}.json: {persist: true, cache: false}

  # Table II(a)-(d): the paper's method, CMA-ES from the MLP's prediction, on every test condition
  # (`dvc repro refine_nn@throw90` runs one)
  refine_nn:
    foreach: ${profile.settings}
    do:
      cmd: python stages/refine_nn.py ${item}
      deps:
        - stages/refine_nn.py
        - stages/common.py
        - data/conditions/${item}/test.json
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
        - settings.${item}
        - profile.grasp
        - profile.throw
      outs:
        - results/refine_eval/${item}/mlp_cmaes: {persist: true, cache: false}
      metrics:
        - metrics/refine_nn/${item}.json: {persist: true, cache: false}
        - metrics/timing/refine_nn/${item}.json: {persist: true, cache: false}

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
      - metrics/baselines/${item.setting}/${item.method}.json: {persist: true, cache: false}
      - metrics/timing/baselines/${item.setting}/${item.method}.json: {persist: true, cache: false}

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
        - metrics/ablations/${item}.json: {persist: true, cache: false}
        - metrics/timing/ablations/${item}.json: {persist: true, cache: false}

  report:
    cmd: python stages/report.py
    deps: [stages/report.py, stages/common.py, src/spirob_olr/pipeline/report.py, src/spirob_olr/pipeline/figures.py,
           src/spirob_olr/viz,           src/spirob_olr/pipeline/provenance.py,
           metrics/conditions.json, metrics/experts, models/warmstart, metrics/warmstart_history.json,
           metrics/refine, metrics/refine_nn, metrics/baselines, metrics/ablations, data/conditions, results/refine_eval,
           reports/benchmarks/reproducibility.json,
           results/ablations]
    params: [profile, settings, model.start, model.start_candidates, success.verify_timestep_divisor,
             objective.speed_hinge, objective.speed_margin, objective.direction_angle, sim.timestep_s]
    outs:
      - reports/grasp.md: {persist: true, cache: false}
      - reports/comparisons.md: {persist: true, cache: false}
      - reports/throw.md: {persist: true, cache: false}
      - reports/figures: {persist: true, cache: false}
      - plots/anytime: {persist: true, cache: false}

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
      - data/hardware/export: {persist: true, cache: false}
      # the obstacle re-refinements' records (obstacle/<condition_id>.json) survive a stopped run and are
      # reused; the stage deletes an earlier run's trial folders itself, once the new trials are written
      - results/hardware: {persist: true, cache: false}
      - reports/hardware.md: {persist: true, cache: false}
    metrics:
      - metrics/hardware.json: {persist: true, cache: false}
      - metrics/timing/hardware.json: {persist: true, cache: false}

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
