# Diagnostics variant: no tangential dashpot in the shear (normal dashpot unchanged, damping ratio 0.3).
# How much of the fast energy is tangential contact ringing? The packing is the baseline's (the switch
# acts on the shear deck only: re-consolidation and shear), so only the shear differs from v0.02.
results: results/diagnostics/tdamp_off
material:
  tangential_damping: false
