"""Readers of the run outputs: timeseries, histograms, dumps and atomic writers (:mod:`.io`), per-metre units
(:mod:`.units`), histograms of a displacement window from snapshots (:mod:`.window`)."""
