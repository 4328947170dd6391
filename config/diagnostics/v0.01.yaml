# Diagnostics variant: shear speed 0.01 m/s (the base is 0.02). Does the fast band follow the drive?
# The start-up collapse lasts ~0.2 s whatever the drive (docs/measured/fig5-diagnostics.md, section 4), so the
# steady window starts at max(4 mm, 0.2 s x v) = 0.004 m.
results: results/diagnostics/v0.01
loading:
  shear_velocity: 0.01
analysis:
  fig5_window: [0.004, null]
