# @package _global_
# What every benchmark's Hydra app shares (conf/benchmark/<name>.yaml composes it after the pipeline's config;
# benchmarks/report_io.py sets hydra.job.name to <name>): no change of directory, and Hydra's run and sweep
# directories (its .hydra/ and log) under outputs/benchmarks/<name>/, never in the repository root.
hydra:
  job:
    chdir: false       # relative paths stay relative to where the command runs
  run:
    dir: outputs/benchmarks/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/benchmarks/${hydra.job.name}/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  help:
    app_name: benchmarks/${hydra.job.name}.py
    header: |
      ${hydra.help.app_name}: what it measures and its options are in its docstring.
      Overrides: benchmark.<key>=<value> (the `benchmark:` keys below) or any pipeline config key;
      --multirun sweeps (e.g. sim.timestep_s=0.001,0.002); --cfg job shows the composed config.
      Exit status 2: a bad option (checked for every job before any work).
