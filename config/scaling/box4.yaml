# Scaling variant box4: the paper's blocks in a 2.4 x 1.6 m box (about 16x the blocks): through SLURM, docs/scaling.md.
# Written by tools/make_scaling_configs.py from analysis/studies/scaling.py's rules (do not edit by hand):
#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/box4.yaml
block_sizes:
  large: {width: 0.04, height: 0.06, resolution: 2, ratio: 2, orientations: 12, dt: auto}
box: {length: 2.4, target_height: 1.6, thickness: 0.0, flange: 0.32, wall_half_depth: 0.16}
loading: {sigma_n: 5760.0, shear_velocity: 0.02, displacement: 0.24, ramp_time: 0.2}
numerics:
  settle_time: 4.0
  dump_interval: 0.4
  checkpoint_interval: 1.0
  progress_interval: 0.2
  histogram_interval: 0.4
  reconsolidation: {enabled: true, min_time: 0.4, max_time: 8.0}
  ke_block: 1.0e-08
  histogram_force_range: [0.001, 10000.0]
analysis:
  force_window: [0.04, 0.24]
  fig5_window: [0.016, null]
  sawtooth: {drop_threshold: 0.05, smooth_window: 0.008}
  diagnostics: {fast_speed: 0.1, spectrum_segment: 0.12, bump_band: 0.2}
scaling: {block_factor: 1.0, box_factor: 4.0, speed_factor: 1.0, load_rule: constant, series: box}
results: results/scaling/box4
seeds: [1, 2]
resources:
  shear: {runtime: 720, mem_mb: 4000}
  pack: {runtime: 120, mem_mb: 4000}
