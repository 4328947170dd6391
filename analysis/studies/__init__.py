"""Studies beyond the campaign: time-step convergence (:mod:`.dt_convergence`), scaling (:mod:`.scaling` the
scale rules, :mod:`.scaling_report`, :mod:`.scaling_figures`), block shape (:mod:`.shape_report`), the
diagnostics variants side by side (:mod:`.diagnostics_summary`), and a study's variants (:mod:`.variants`)."""
