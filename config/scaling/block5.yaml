# Scaling variant block5: blocks 20 x 30 cm in a 3 x 2 m box, 0.02 m/s.
# Written by tools/make_scaling_configs.py from analysis/studies/scaling.py's rules (do not edit by hand):
#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/block5.yaml
block_sizes:
  large: {width: 0.2, height: 0.3, resolution: 2, ratio: 2, orientations: 12, dt: auto}
box: {length: 3.0, target_height: 2.0, thickness: 0.0, flange: 0.4, wall_half_depth: 0.2}
loading: {sigma_n: 28800.0, shear_velocity: 0.02, displacement: 0.3, ramp_time: 0.25}
numerics:
  settle_time: 5.0
  dump_interval: 0.5
  checkpoint_interval: 1.25
  progress_interval: 0.25
  histogram_interval: 0.5
  reconsolidation: {enabled: true, min_time: 0.5, max_time: 10.0}
  ke_block: 1.25e-06
  histogram_force_range: [0.1, 1000000.0]
analysis:
  force_window: [0.05, 0.3]
  fig5_window: [0.02, null]
  sawtooth: {drop_threshold: 0.05, smooth_window: 0.01}
  diagnostics: {fast_speed: 0.1, spectrum_segment: 0.15, bump_band: 0.2}
scaling: {block_factor: 5.0, box_factor: 1.0, speed_factor: 1.0, load_rule: lithostatic, series: block}
results: results/scaling/block5
