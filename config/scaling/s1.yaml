# Scaling variant s1: the paper's geometry and loading (the scale-1 point of every series).
# Written by tools/make_scaling_configs.py from analysis/studies/scaling.py's rules (do not edit by hand):
#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/s1.yaml
block_sizes:
  large: {width: 0.04, height: 0.06, resolution: 2, ratio: 2, orientations: 12, dt: auto}
box: {length: 0.6, target_height: 0.4, thickness: 0.0, flange: 0.08, wall_half_depth: 0.04}
loading: {sigma_n: 5760.0, shear_velocity: 0.02, displacement: 0.06, ramp_time: 0.05}
numerics:
  settle_time: 1.0
  dump_interval: 0.1
  checkpoint_interval: 0.25
  progress_interval: 0.05
  histogram_interval: 0.1
  reconsolidation: {enabled: true, min_time: 0.1, max_time: 2.0}
  ke_block: 1.0e-08
  histogram_force_range: [0.001, 10000.0]
analysis:
  force_window: [0.01, 0.06]
  fig5_window: [0.004, null]
  sawtooth: {drop_threshold: 0.05, smooth_window: 0.002}
  diagnostics: {fast_speed: 0.1, spectrum_segment: 0.03, bump_band: 0.2}
scaling: {block_factor: 1.0, box_factor: 1.0, speed_factor: 1.0, load_rule: lithostatic, series: reference}
results: results/scaling/s1
