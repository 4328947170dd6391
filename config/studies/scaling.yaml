# The scaling study (issue 16, docs/scaling.md): how findings 1-3 change with the number of blocks and with
# block size. One study, one command; every scale below is the campaign again with the keys the scale rules
# of analysis/studies/scaling.py give it (scale_overrides: box, blocks, loading, timed numerics, windows, dt:
# auto), merged over this file (and config.yaml), in its own output root results/scaling/<scale>/
# (workflow/rules/scaling.smk); then the report over every scale:
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/scaling.yaml    # -> results/scaling/report.md
#
# Large blocks (the paper's Fig. 5 configuration, 87 blocks), the paper's four cases, 3 seeds.
study: scaling
results: results/scaling
sizes: [large]
seeds: [1, 2, 3]
cases: [mu0.1, mu0.4, mu0.7, ratedep]
analysis:
  fig4_panels: [[large, 1]]

# scale name -> series (reference | block | block_speed | box; the loading rule is the series',
# analysis/studies/scaling.py SERIES_LOAD), factors block / box / speed (default 1), optional seeds and
# resources; `planned: true`: not part of the study's target (too big for this machine: run it through
# SLURM, docs/scaling.md; the report lists it, and reads it once its runs table exists)
scales:
  s1: {series: reference}                          # the paper's geometry and loading (the scale-1 point of every series)
  block5: {series: block, block: 5}                # blocks 20 x 30 cm in a 3 x 2 m box, 0.02 m/s
  block25: {series: block, block: 25}              # blocks 1 x 1.5 m (metre scale) in a 15 x 10 m box, 0.02 m/s
  block5v: {series: block_speed, block: 5, speed: 5}      # blocks x5 sheared at 0.1 m/s (speed scaled with size)
  block25v: {series: block_speed, block: 25, speed: 25}   # blocks x25 sheared at 0.5 m/s
  box2: {series: box, box: 2, seeds: [1, 2]}       # the paper's blocks in a 1.2 x 0.8 m box (about 4x the blocks)
  box4:                                            # the paper's blocks in a 2.4 x 1.6 m box (about 16x the blocks)
    series: box
    box: 4
    seeds: [1, 2]
    planned: true
    resources: {shear: {runtime: 720, mem_mb: 4000}, pack: {runtime: 120, mem_mb: 4000}}
