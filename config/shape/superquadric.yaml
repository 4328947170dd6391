# Shape study variant: flat-faced superquadric blocks (docs/superquadric.md), one superquadric per block,
# |x/(b/2)|^8 + |y/(a/2)|^8 + |z/(t/2)|^8 = 1: flat faces (no bumps), corners rounded (area -2.15 %),
# contacts with rolling_friction face; run by bin/liggghts-superquadric (engine.binary_superquadric,
# built by the rule engine_superquadric). Same size, thickness (t = 26.7 mm) and dt as today's clumps.
results: results/shape/superquadric
block_sizes:
  large:
    width: 0.04
    height: 0.06
    resolution: 2
    ratio: 2
    block_model: superquadric
    blockiness: 8
    dt: 8.0e-6
