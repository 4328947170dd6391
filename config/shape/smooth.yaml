# Shape study variant: the smoothest clumps affordable here (docs/shape.md): 24 spheres of radius
# 10 mm on the perimeter only, spacing 5 mm (ratio 4): bumps 0.157 mm (today 0.585 / 0.847 mm), nesting
# angle 7.2 deg (today 12.0 / 14.5 deg), outline area error -4.1 % (today -8.1 %); 3 x the spheres.
# dt: the stability check allows <= 7.97e-6 s for this template (numerics.dt_safety x dt_c; 24 sphere
# shares of the block mass), so 7.5e-6 s.
results: results/shape/smooth
block_sizes:
  large:
    width: 0.04
    height: 0.06
    resolution: 2
    ratio: 4
    layout: perimeter
    corner_radius: 0.01
    orientations: 12
    dt: 7.5e-6
