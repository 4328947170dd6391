# Statistics campaign: bootstrap intervals over seeds of each finding's metric (analysis/measures/stats.py).
# Large blocks only (the paper's Fig. 5 configuration; ~30 s per shear run here), 8 seeds, all four
# cases = 32 shear runs + 8 packings, ~10 min on 2 cores. Merged over config.yaml like config/ci.yaml:
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/stats.yaml
#
# Outputs under results/stats/ (the campaign's results/ stay as they are); the report's "over seeds"
# tables then carry 95 % intervals from 8 seeds and verdicts "holds at 95 %" / "not shown at 95 %".
# More seeds: extend the list (analysis.bootstrap.min_seeds = 3 is the least that gives a verdict).
results: results/stats
sizes: [large]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
cases: [mu0.1, mu0.4, mu0.7, ratedep]

analysis:
  fig4_panels: [[large, 1], [large, 2]]   # the paper's large-block panels first; seeds 3-8 are added after them
  fig5_size: large
  fig5_seed: 1
