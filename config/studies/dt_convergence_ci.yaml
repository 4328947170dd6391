# CI box of the time-step convergence study (tests/test_dt_convergence.py, campaign tier): merged over
# config/studies/dt_convergence.yaml, a 0.24 x 0.24 m box of large blocks (the smallest config/'s checks
# allow: 4 block lengths each way), 3 mm of shear, 2 seeds; about a second of CPU per job.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/dt_convergence.yaml config/studies/dt_convergence_ci.yaml
results: results/dt_convergence_ci
seeds: [1, 2]

box:
  length: 0.24               # [m]
  target_height: 0.24        # [m]

loading:
  displacement: 0.003        # [m] 0.15 s of shear at 0.02 m/s

numerics:
  settle_time: 0.3           # [s]
  reconsolidation: {enabled: true, min_time: 0.05, max_time: 0.2}
  dump_interval: 0.05        # [s]
  histogram_interval: 0.025  # [s]
  checkpoint_interval: 0.1   # [s]
  progress_interval: 0.05    # [s]

analysis:
  force_window: [0.001, 0.003]  # [m]
  fig5_window: [0.0015, null]   # [m]
  sawtooth:
    smooth_window: 0.001     # [m]
