# The pipeline. Parameters come from params.yaml, which is composed from conf/
# (`dvc exp run` composes it; `dvc repro` reads the committed file).
# Per-condition stages checkpoint one JSON per condition (persist: true), so
# a killed `dvc repro` resumes where it stopped. Code deps list the modules a
# stage's results depend on (not the whole package), so editing figures, the
# CLI or the report does not recompute the experts.
stages:
  build_model:
    cmd: python stages/build_model.py
    deps: [stages/build_model.py, src/spirob_olr/robot]
    params: [robot, object, sim]
    outs: [data/robot/spirob.xml, data/robot/units.json]

  physics_check:
    cmd: python stages/physics_check.py
    deps: [stages/physics_check.py, src/spirob_olr/robot, src/spirob_olr/sim, src/spirob_olr/pipeline/physics.py]
    params: [robot, object, sim, horizon_s, parallel]
    metrics:
      - metrics/physics.json: {cache: false}
    outs:
      - plots/physics_probe_grasp.png: {cache: false}

  sample_conditions:
    cmd: python stages/sample_conditions.py
    deps: [stages/sample_conditions.py, src/spirob_olr/conditions.py, src/spirob_olr/robot, src/spirob_olr/sim,
           src/spirob_olr/pipeline/sampling.py, src/spirob_olr/viz/workspace.py]
    params: [robot, object, sim, workspace, profile.grasp, parallel.nthread]
    outs: [data/conditions]
    metrics:
      - metrics/conditions.json: {cache: false}

  generate_experts:
    cmd: python stages/generate_experts.py
    deps: [stages/generate_experts.py, data/conditions/grasp/train.json, src/spirob_olr/pipeline/experts.py,
           src/spirob_olr/robot, src/spirob_olr/sim, src/spirob_olr/actuation.py, src/spirob_olr/objectives.py,
           src/spirob_olr/success.py, src/spirob_olr/problem.py, src/spirob_olr/conditions.py, src/spirob_olr/optim,
           src/spirob_olr/config.py, src/spirob_olr/pipeline/jobs.py, src/spirob_olr/pipeline/parallel.py]
    params: [robot, object, sim, objective, success, actuation, optimizer, horizon_s, seed,
             profile.expert_budget, profile.expert_stop_on_success, parallel]
    outs:
      - data/experts/grasp: {persist: true}
    metrics:
      - metrics/experts_grasp.json: {cache: false}
      - metrics/timing/experts_grasp.json: {cache: false}

  train_warmstart:
    cmd: python stages/train_warmstart.py
    deps: [stages/train_warmstart.py, data/experts/grasp, src/spirob_olr/learn, src/spirob_olr/pipeline/experts.py]
    params: [model, actuation]
    outs: [models/warmstart]
    metrics:
      - metrics/warmstart.json: {cache: false}
      - metrics/timing/warmstart.json: {cache: false}

  refine_eval:
    cmd: python stages/refine_eval.py
    deps: [stages/refine_eval.py, data/conditions/grasp/test.json, models/warmstart, src/spirob_olr/learn,
           src/spirob_olr/pipeline/refine.py,
           src/spirob_olr/robot, src/spirob_olr/sim, src/spirob_olr/actuation.py, src/spirob_olr/objectives.py,
           src/spirob_olr/success.py, src/spirob_olr/problem.py, src/spirob_olr/conditions.py, src/spirob_olr/optim,
           src/spirob_olr/config.py, src/spirob_olr/pipeline/jobs.py, src/spirob_olr/pipeline/parallel.py]
    params: [robot, object, sim, objective, success, actuation, optimizer, horizon_s, seed,
             profile.refine_budget, parallel]
    outs:
      - results/refine_eval/grasp: {persist: true}
    metrics:
      - metrics/refine_grasp.json: {cache: false}
      - metrics/timing/refine_grasp.json: {cache: false}

  report:
    cmd: python stages/report.py
    deps: [stages/report.py, src/spirob_olr/pipeline/report.py, metrics/conditions.json,
           metrics/experts_grasp.json, metrics/warmstart.json, metrics/refine_grasp.json]
    params: [profile]
    outs:
      - reports/grasp.md: {cache: false}
