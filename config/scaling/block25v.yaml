# Scaling variant block25v: blocks x25 sheared at 0.5 m/s (speed scaled with size).
# Written by tools/make_scaling_configs.py from analysis/studies/scaling.py's rules (do not edit by hand):
#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/block25v.yaml
block_sizes:
  large: {width: 1.0, height: 1.5, resolution: 2, ratio: 2, orientations: 12, dt: auto}
box: {length: 15.0, target_height: 10.0, thickness: 0.0, flange: 2.0, wall_half_depth: 1.0}
loading: {sigma_n: 144000.0, shear_velocity: 0.5, displacement: 1.5, ramp_time: 0.05}
numerics:
  settle_time: 25.0
  dump_interval: 0.1
  checkpoint_interval: 0.25
  progress_interval: 0.05
  histogram_interval: 0.1
  reconsolidation: {enabled: true, min_time: 2.5, max_time: 50.0}
  ke_block: 0.00015625
  histogram_force_range: [10.0, 100000000.0]
analysis:
  force_window: [0.25, 1.5]
  fig5_window: [0.1, null]
  sawtooth: {drop_threshold: 0.05, smooth_window: 0.05}
  diagnostics: {fast_speed: 0.1, spectrum_segment: 0.75, bump_band: 0.2}
scaling: {block_factor: 25.0, box_factor: 1.0, speed_factor: 25.0, load_rule: lithostatic, series: block_speed}
results: results/scaling/block25v
