# Diagnostics variant: shear speed 0.02 m/s, the campaign value: the baseline of both sweeps (speed, damping).
# The start-up collapse lasts ~0.2 s whatever the drive (docs/measured/fig5-diagnostics.md, section 4), so the
# steady window starts at max(4 mm, 0.2 s x v) = 0.004 m.
results: results/diagnostics/v0.02
loading:
  shear_velocity: 0.02
analysis:
  fig5_window: [0.004, null]
