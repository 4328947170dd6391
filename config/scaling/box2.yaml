# Scaling variant box2: the paper's blocks in a 1.2 x 0.8 m box (about 4x the blocks).
# Written by tools/make_scaling_configs.py from analysis/studies/scaling.py's rules (do not edit by hand):
#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/box2.yaml
block_sizes:
  large: {width: 0.04, height: 0.06, resolution: 2, ratio: 2, orientations: 12, dt: auto}
box: {length: 1.2, target_height: 0.8, thickness: 0.0, flange: 0.16, wall_half_depth: 0.08}
loading: {sigma_n: 5760.0, shear_velocity: 0.02, displacement: 0.12, ramp_time: 0.1}
numerics:
  settle_time: 2.0
  dump_interval: 0.2
  checkpoint_interval: 0.5
  progress_interval: 0.1
  histogram_interval: 0.2
  reconsolidation: {enabled: true, min_time: 0.2, max_time: 4.0}
  ke_block: 1.0e-08
  histogram_force_range: [0.001, 10000.0]
analysis:
  force_window: [0.02, 0.12]
  fig5_window: [0.008, null]
  sawtooth: {drop_threshold: 0.05, smooth_window: 0.004}
  diagnostics: {fast_speed: 0.1, spectrum_segment: 0.06, bump_band: 0.2}
scaling: {block_factor: 1.0, box_factor: 2.0, speed_factor: 1.0, load_rule: constant, series: box}
results: results/scaling/box2
seeds: [1, 2]
