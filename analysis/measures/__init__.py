"""Measures: pure functions of the physics on plain arrays. Mean force, sawtooth, 1D bimodality and energy
books (:mod:`.metrics`), the two-cloud test of finding 3 (:mod:`.two_clouds`), the diagnostics
(:mod:`.diagnostics`) and their resampler (:mod:`.resample`), the drag test's roughness (:mod:`.roughness`),
bootstrap intervals over seeds (:mod:`.stats`), the friction laws (:mod:`.friction`, :mod:`.rate_state`)."""
