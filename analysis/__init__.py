"""iceshear analysis: friction law, readers, per-run tables, metrics, figures and report.

Everything here is plain numpy/pandas/matplotlib so it can be unit-tested on synthetic data;
the Snakefile calls the thin command-line entry points in :mod:`analysis.cli`.
"""

__all__ = ["friction", "io", "metrics", "tables", "figures", "report", "config", "sim"]
