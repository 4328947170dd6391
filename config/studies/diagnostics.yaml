# Diagnostics: "why the fast energy is where it is" (docs/pipeline.md, Diagnostics). One study, one
# command; every variant below is the campaign again with the variant's keys merged over this file (and
# config.yaml), in its own output root results/diagnostics/<variant>/ (workflow/rules/diagnostics.smk):
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/diagnostics.yaml   # -> results/diagnostics/report.md
#
# Large blocks, the three cases of Fig. 5's reading, 3 seeds per variant (analysis.bootstrap.min_seeds: a
# seed scatter and intervals for every variant): 6 variants x 3 cases x 3 seeds = 54 large shears.
study: diagnostics
results: results/diagnostics
sizes: [large]
seeds: [1, 2, 3]
cases: [mu0.1, mu0.7, ratedep]
analysis:
  fig4_panels: [[large, 1]]

diagnostics:
  baseline: v0.02                       # the variant both sweeps start from
  drive: [v0.01, v0.02, v0.04]          # the drive-speed sweep
  damping: [zeta0.05, v0.02, zeta0.7, tdamp_off]   # the damping sweep
  variants:
    # shear speed 0.02 m/s, the campaign value: the baseline of both sweeps. The start-up collapse lasts
    # ~0.2 s whatever the drive (docs/measured/fig5-diagnostics.md, section 4), so every speed variant's steady
    # window starts at max(4 mm, 0.2 s x v).
    v0.02:
      loading: {shear_velocity: 0.02}
      analysis: {fig5_window: [0.004, null]}
    # shear speed 0.01 and 0.04 m/s: does the fast band follow the drive?
    v0.01:
      loading: {shear_velocity: 0.01}
      analysis: {fig5_window: [0.004, null]}
    v0.04:
      loading: {shear_velocity: 0.04}
      analysis: {fig5_window: [0.008, null]}
    # damping ratio 0.05 and 0.7 (normal and tangential dashpots; the base is 0.3): how much of the fast
    # energy is dashpot work? The packing is made with the same ratio (material.damping_ratio is shared by
    # pack and shear), so the specimen differs too.
    zeta0.05:
      material: {damping_ratio: 0.05}
    zeta0.7:
      material: {damping_ratio: 0.7}
    # no tangential dashpot in the shear (normal dashpot unchanged, ratio 0.3): how much of the fast energy
    # is tangential contact ringing? The switch acts on the shear deck only (re-consolidation and shear),
    # so the packing is the baseline's.
    tdamp_off:
      material: {tangential_damping: false}
