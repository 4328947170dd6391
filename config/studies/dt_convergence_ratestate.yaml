# Time-step convergence of the rate-and-state case (issue 21, 1): the ratestate case sheared at the previous
# campaign step of large blocks (8e-6 s, factor 2 of today's 4e-6 s) and at today's, on the same packings
# (3 seeds, full box). Merged over config.yaml and config/studies/dt_convergence.yaml's machinery:
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/dt_convergence.yaml config/studies/dt_convergence_ratestate.yaml
#
# 1 case x 2 dt x 3 seeds = 6 shears + 3 packings. The reference-case ratios of the report need the
# reference case (ratedep), which this study does not run: those rows read n/a.
results: results/dt_convergence_ratestate
cases: [ratestate]
dt_convergence:
  factors: [2.0, 1.0]        # [-] 8e-6 s (the step the explicit scheme ran the campaign at) and 4e-6 s
