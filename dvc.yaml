# The pipeline. Parameters come from params.yaml, which is composed from conf/
# (`dvc exp run` composes it; `dvc repro` reads the committed file).
stages:
  build_model:
    cmd: python stages/build_model.py
    deps:
      - stages/build_model.py
      - src/spirob_olr/robot
    params:
      - robot
      - object
      - sim
    outs:
      - data/robot/spirob.xml
      - data/robot/units.json

  physics_check:
    cmd: python stages/physics_check.py
    deps:
      - stages/physics_check.py
      - src/spirob_olr/robot
      - src/spirob_olr/sim
      - src/spirob_olr/pipeline/physics.py
    params:
      - robot
      - object
      - sim
      - horizon_s
      - parallel
    metrics:
      - metrics/physics.json:
          cache: false
    outs:
      - plots/physics_probe_grasp.png:
          cache: false
