# Shape study variant: today's clumps (2 x 4 spheres of d = 2/3 of the short side, the campaign's
# block_sizes.large of config.yaml). Roughness: docs/shape.md.
results: results/shape/clump
