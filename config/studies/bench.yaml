# The contact-model and integrator benchmark (docs/benchmark.md) as a workflow target: the rule bench_contact
# runs tools/bench_contact.py (stock hooke/stiffness + history against our models and integrator on one packed
# shear deck, interleaved repeats; the tool stamps its output with commit, engine key, machine and load), the
# rule bench_report writes the stamped report with the job's CPU time (workflow/rules/bench.smk):
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/bench.yaml    # -> results/bench/report.md
#
# (`make bench` runs this and copies results/bench/bench_contact.txt to docs/measured/bench_contact.txt.) The
# benchmark takes both cores (threads: it times; nothing else runs beside it). The campaign's keys are
# merged in but unused: the tool has its own deck settings (its options, bench.args).
study: bench
results: results/bench

bench:
  # extra options of tools/bench_contact.py (its --help), e.g. the smoke test (~1 min):
  # [--L, "0.2", --H, "0.13", --d-shear, "0.002", --repeats, "1"]
  args: []
