"""iceshear analysis, by role: set-up of the runs, readers of their outputs, measures, tables, report, studies.

* :mod:`analysis.setup`: the configuration (schema, checks, the findings' spec), block geometry and the
  stable time step, the deck registry and the deck jobs, the block templates;
* :mod:`analysis.readers`: run outputs (timeseries, histograms, dumps), per-metre units, windowed histograms;
* :mod:`analysis.measures`: pure functions of the physics (mean force, sawtooth, energy books, the two-cloud
  test, diagnostics, roughness, bootstrap statistics, the friction laws);
* :mod:`analysis.tables`: per-run tables, the aggregate, and the findings (the one place their ratios are
  computed);
* :mod:`analysis.report`: the campaign report, its figures, Markdown helpers;
* :mod:`analysis.studies`: time-step convergence, scaling, shape, diagnostics variants.

Everything here is plain numpy/pandas/matplotlib so it can be unit-tested on synthetic data;
the Snakefile calls the thin command-line entry points in :mod:`analysis.cli`.
"""

__all__ = ["cli", "measures", "readers", "report", "setup", "studies", "tables"]
