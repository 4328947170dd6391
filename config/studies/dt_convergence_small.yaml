# Time-step convergence of small blocks (issue 29, 1): the small-block packings sheared at the campaign's
# step (block_sizes.small.dt, 5e-6 s) and at half of it (2.5e-6 s), paired on the same packings, the
# paper's four cases. Merged over config/studies/dt_convergence.yaml (its machinery and factors):
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/dt_convergence.yaml config/studies/dt_convergence_small.yaml
#
# Made in pieces of seeds (a small shear: ~4-5 CPU-min at 5e-6 s, twice that at half the step; the report's
# cost table has the measured ones): extend `seeds` and re-run; Snakemake makes only the new runs. Each
# piece's stamped report and per-run metrics are committed under docs/measured/dt_convergence_small/.
# The rate-and-state case is one more name in `cases` (run on the engine its solve stays on).
results: results/dt_convergence_small
sizes: [small]
seeds: [1, 2]
cases: [mu0.1, mu0.4, mu0.7, ratedep]

analysis:
  fig4_panels: [[small, 1]]
  fig5_size: small
  fig5_seed: 1
  specimen_seed: 1
