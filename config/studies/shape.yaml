# The shape study (docs/shape.md): do the findings depend on the block model? One study, one command; every
# block model below is the campaign again with the model's keys merged over this file (and config.yaml), in
# its own output root results/shape/<model>/, plus the roughness drag tests of the model's template
# (inputs/roughness/drag.in) in results/shape/roughness/; then the report (workflow/rules/shape.smk):
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/shape.yaml    # -> results/shape/report.md
#
# Large blocks (87 per specimen: the cheap size), three seeds (analysis.bootstrap.min_seeds: intervals
# with a verdict), the four cases the three findings compare (finding 1: ratedep vs mu0.1, mu0.4,
# mu0.7; finding 2: vs mu0.1; finding 3: vs mu0.1 and mu0.7).
study: shape
results: results/shape
sizes: [large]
seeds: [1, 2, 3]
cases: [mu0.1, mu0.4, mu0.7, ratedep]
analysis:
  fig4_panels: [[large, 1]]

shape:
  size: large                 # the block size the drag tests and the report read
  # the drag tests of every model: [bed, mu]; free blocks need friction to stay in place (at mu = 0 the pressed
  # bed blocks are squeezed out of the row); none: the flat floor, the control of the measurement
  drags: [[fixed, 0.0], [fixed, 0.1], [fixed, 0.4], [fixed, 0.7], [free, 0.1], [free, 0.4], [free, 0.7], [none, 0.4]]
  # a campaign root whose drops the report also tests against the bump period (null: none), e.g. results
  campaign: null
  models:
    # today's clumps (2 x 4 spheres of d = 2/3 of the short side, the campaign's block_sizes.large of
    # config.yaml). Roughness: docs/shape.md.
    clump: {}
    # the smoothest clumps affordable here (docs/shape.md): 24 spheres of radius 10 mm on the perimeter only,
    # spacing 5 mm (ratio 4): bumps 0.157 mm (today 0.585 / 0.847 mm), nesting angle 7.2 deg (today 12.0 /
    # 14.5 deg), outline area error -4.1 % (today -8.1 %); 3 x the spheres. dt: the stability check allows
    # <= 7.97e-6 s for this template (numerics.dt_safety x dt_c; 24 sphere shares of the block mass), so 7.5e-6 s.
    smooth:
      block_sizes:
        large: {width: 0.04, height: 0.06, resolution: 2, ratio: 4, layout: perimeter, corner_radius: 0.01,
                orientations: 12, dt: 7.5e-6}
    # flat-faced superquadric blocks (docs/superquadric.md), one superquadric per block,
    # |x/(b/2)|^8 + |y/(a/2)|^8 + |z/(t/2)|^8 = 1: flat faces (no bumps), corners rounded (area -2.15 %),
    # contacts with rolling_friction face; run by bin/liggghts-superquadric (engine.binary_superquadric,
    # built by the rule engine_superquadric). Same size, thickness (t = 26.7 mm) and dt as today's clumps.
    superquadric:
      block_sizes:
        large: {width: 0.04, height: 0.06, resolution: 2, ratio: 2, block_model: superquadric, blockiness: 8,
                dt: 8.0e-6}
