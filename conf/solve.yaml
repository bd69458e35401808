# `spirob-olr solve`, a Hydra app: the pipeline's config plus what one solve adds. One condition of a
# pipeline setting (`setting=throw45`), object start at (solve.x_m, solve.z_m), a refiner (`method=`, CMA-ES)
# from the neutral start.
# `--multirun` runs every job through the joblib launcher, one directory per job in its own sweep directory
# (${solve.out}_sweep/<time>, never solve.out, which single runs overwrite), and writes sweep_summary.csv / .json
# there at the end (callback below). Each solve, and each sweep with its jobs, is an MLflow run
# (experiment <tracking.experiment>-solve in tracking.store).
defaults:
  - config
  - override hydra/launcher: joblib
  - override hydra/job_logging: stdout  # nothing logs through `logging`: no empty solve.log beside the solution
  - _self_

method: cmaes         # a key of `refiners` (conf/refiner/): cmaes, de, nelder_mead, spsa, turbo
setting: grasp        # a key of `settings` in config.yaml: grasp, throw135, throw45, throw90
warm_start: null      # a trained warm start (models/warmstart): start from its model.start proposal, not neutral

hydra:
  job:
    name: solve
    chdir: false       # relative paths (solve.out, data/) stay relative to where the command runs
  run:
    dir: ${solve.out}
  sweep:
    dir: ${solve.out}_sweep/${now:%Y-%m-%d_%H-%M-%S}  # --out DIR sets it for a sweep
    subdir: ${hydra.job.num}
  launcher:
    n_jobs: ${parallel.n_jobs}  # jobs at once, each with parallel.nthread rollout threads
  help:
    app_name: spirob-olr solve
    header: |
      spirob-olr solve: CMA-ES from the neutral start for one condition of a setting.
      Overrides: setting=grasp|throw135|throw45|throw90, object.x= object.z= (m; solve.x_m, solve.z_m),
      budget= (optimizer.budget, rollouts), seed=, or any config key; --out DIR (solve.out; a sweep's
      directory with --multirun, default solve.out + _sweep/<time>).
      --multirun sweeps (e.g. seed=0,1 object.x=-0.1,0.1); --cfg job shows the composed config.
      Every solve (and every sweep, its jobs nested) is logged to MLflow: experiment <tracking.experiment>-solve
      in tracking.store.
      Exit status: 0 a verified success (every job of a sweep), 3 none within the budget, 2 bad input
      (checked for every job before any work; the traceback only with --verbose or HYDRA_FULL_ERROR=1).
    template: |
      ${hydra.help.header}
      == Config groups ==
      $APP_CONFIG_GROUPS
  callbacks:
    sweep_summary:
      _target_: spirob_olr.cli.SweepSummary
