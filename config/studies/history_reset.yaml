# What the reset of a parted pair's history (issue 27, section 2) does to the campaign's findings:
# the campaign's large-block specimens of seeds 1 and 2 (the campaign's own; seed 2 at mu = 0.7 jammed), all five cases, made and sheared once at the commit
# before the reset (af7c740) and once after it, each in its own checkout; tools/compare_runs.py then
# puts each run's metrics (mean force, sawtooth, stored energy, books) side by side and calls a run
# jammed from its stored elastic energy (docs/measured/history_reset/report.md says how).
#
#   (at af7c740)  .venv/bin/snakemake --cores 2 --configfile /path/to/this.yaml --config results=results/history_reset_before
#   (here)        .venv/bin/snakemake --cores 2 --configfile config/studies/history_reset.yaml
#   .venv/bin/python tools/compare_runs.py BEFORE/results/history_reset_before results/history_reset \
#        --out docs/measured/history_reset
results: results/history_reset
sizes: [large]
seeds: [1, 2]          # more seeds: extend the list (a large shear: 70-80 CPU-s here, rate_state ~200; results/benchmarks/)
cases: [mu0.1, mu0.4, mu0.7, ratedep, ratestate]

analysis:
  fig4_panels: [[large, 1]]
  fig5_size: large
  fig5_seed: 1
  specimen_seed: 1
