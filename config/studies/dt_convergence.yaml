# Time-step convergence of the paper's findings (issue 21, 1b). Merged over config.yaml like config/ci.yaml:
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/dt_convergence.yaml
#   (target rule dt_convergence; a target goes before --configfile, which takes several files)
#
# Every packing of sizes x seeds (made once, at the size's dt) is sheared with every case at each factor of
# dt_convergence.factors x block_sizes.<size>.dt (the shear deck's own -var dt; re-consolidation included);
# results/dt_convergence/report.md puts the findings' metrics at dt and dt/2 side by side with their seed
# scatter (workflow/rules/dt_convergence.smk, analysis/studies/dt_convergence.py). 4 cases x 2 dt x 3 seeds = 24
# shears + 3 packings of large blocks, the full box.
study: dt_convergence     # `snakemake` without a target makes this study's report
results: results/dt_convergence
sizes: [large]
seeds: [1, 2, 3]
cases: [mu0.1, mu0.4, mu0.7, ratedep]   # the cases compared; the ratestate case is one more name here

dt_convergence:
  factors: [1.0, 0.5]        # [-] shear dt = factor x block_sizes.<size>.dt; the first is the campaign's

analysis:
  fig4_panels: [[large, 1]]
  fig5_size: large
  fig5_seed: 1
