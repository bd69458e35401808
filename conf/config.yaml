# Root Hydra config. `dvc exp run` composes this into params.yaml (DVC's Hydra
# integration, see .dvc/config); `dvc repro` reads params.yaml. Edit here, then
# run `spirob-olr compose-params` (or `dvc exp run`) to refresh params.yaml.
defaults:
  - robot: measured_spirob
  - object: cylinder15
  - sim: default
  - objective: default
  - success: default
  - actuation: default
  - optimizer: cmaes
  # every refiner by name (conf/refiner/<method>.yaml: the _target_ Hydra instantiates and its options)
  - refiner@refiners.cmaes: cmaes
  - refiner@refiners.de: de
  - refiner@refiners.nelder_mead: nelder_mead
  - refiner@refiners.spsa: spsa
  - refiner@refiners.turbo: turbo
  - refiner@refiners.ws_cmaes: ws_cmaes
  - model: mlp
  - profile: quick
  - tracking: mlflow
  - parallel: local
  - hardware: sim
  - _self_

seed: 0
horizon_s: 3.5
solve:                # `spirob-olr solve` (conf/solve.yaml): object start (aliases object.x, object.z)
  x_m: -0.12
  z_m: 0.20
  out: outputs/solve
settings:             # the task settings (one DVC foreach entry each; the profile picks which run; solve's `setting=`)
  grasp: {task: grasp}
  # release directions are measured in the x-z task plane from the +x axis (90 = straight ahead, +z)
  throw135: {task: throw, direction_deg: 135.0, v_min_mps: 0.18}  # the paper's trial 1
  throw45: {task: throw, direction_deg: 45.0, v_min_mps: 0.32}    # trial 2
  throw90: {task: throw, direction_deg: 90.0, v_min_mps: 0.24}    # trial 3
workspace:            # robot-centred box of object start positions (the paper's)
  x_range_m: [-0.228, 0.227]
  z_range_m: [-0.100, 0.450]
