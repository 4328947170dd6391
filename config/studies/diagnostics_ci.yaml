# CI box of the diagnostics study (tests/test_campaign_configs.py, campaign tier): merged over
# config/studies/diagnostics.yaml, every variant in a 0.24 x 0.24 m box of large blocks, 3 mm of shear, one case,
# one seed; about a second of CPU per job. Each speed variant's window moves to its CI place.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/diagnostics.yaml config/studies/diagnostics_ci.yaml
results: results/diagnostics_ci
seeds: [1]
cases: [ratedep]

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

diagnostics:
  variants:
    v0.01: {analysis: {fig5_window: [0.0015, null]}}
    v0.02: {analysis: {fig5_window: [0.0015, null]}}
    v0.04: {analysis: {fig5_window: [0.0015, null]}}
