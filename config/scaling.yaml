# Scaling study base (issue 16, docs/scaling.md): how findings 1-3 change with the number of blocks
# and with block size. One file per scale in config/scaling/, given after this base (both merged over
# config.yaml, later files win); each writes its own output root (key results):
#
#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/block5.yaml
#
# then the scaling report over every root that ran:  .venv/bin/python -m analysis.studies.scaling_report
# Large blocks (the paper's Fig. 5 configuration, 87 blocks), the paper's four cases, 3 seeds.
sizes: [large]
seeds: [1, 2, 3]
cases: [mu0.1, mu0.4, mu0.7, ratedep]
analysis:
  fig4_panels: [[large, 1]]
