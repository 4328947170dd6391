# Shape study base: do the findings depend on the block model? (docs/shape.md). One block model per
# file in config/shape/, given after this base (both merged over config.yaml, later files win); each
# variant writes its own output root (key `results`), like config/diagnostics/. The whole study,
# the roughness drag tests of each model and the report are one command:
#
#   .venv/bin/python tools/shape_study.py          # -> results/shape/report.md
#
# Large blocks (87 per specimen: the cheap size), three seeds (analysis.bootstrap.min_seeds: intervals
# with a verdict), the four cases the three findings compare (finding 1: ratedep vs mu0.1, mu0.4,
# mu0.7; finding 2: vs mu0.1; finding 3: vs mu0.1 and mu0.7).
sizes: [large]
seeds: [1, 2, 3]
cases: [mu0.1, mu0.4, mu0.7, ratedep]
analysis:
  fig4_panels: [[large, 1]]
