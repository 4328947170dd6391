# iceshear — see README.md. `bash tools/setup.sh <target>` installs everything first;
# these targets assume that was done once.
CORES ?= 2
# pytest workers of `make test` (pytest-xdist; --dist loadscope keeps a module's tests and fixtures on
# one worker, so a module's engine runs are made once): the engine tiers are single-process runs
TEST_JOBS ?= $(CORES)
PY := .venv/bin/python

.PHONY: engine engine-superquadric deck-interface test test-fast test-engine test-slurm campaign ci-campaign bench profile clean-results

engine:            ## build (or re-link the cached) engine: bin/liggghts, lib/libliggghts.so
	bash engine/build.sh

engine-superquadric: ## the second build for flat-faced superquadric blocks: bin/liggghts-superquadric (docs/superquadric.md)
	bash engine/build.sh superquadric

deck-interface:    ## write the generated blocks of inputs/lib/vars.in, checks.in, checks.sh, docs/decks.md from analysis/setup/deck_registry.py
	$(PY) tools/make_deck_interface.py

test: engine engine-superquadric  ## the full test suite: unit + engine + slow + campaign + slurm tiers (tests/conftest.py), TEST_JOBS workers
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadscope tests

test-fast:         ## unit tests only (seconds; no engine, slow, campaign or slurm tier, no engine build)
	$(PY) -m pytest -q -m "not engine and not slow and not campaign and not slurm" tests

test-engine: engine engine-superquadric  ## unit + engine tiers (no slow, no campaign, no slurm)
	$(PY) -m pytest -q -m "not slow and not campaign and not slurm" tests

test-slurm: engine   ## the slurm tier alone: starts the local SLURM cluster, runs the CI campaign through it, stops it (root)
	$(PY) -m pytest -q -m slurm tests

campaign: engine   ## the paper campaign (4 cases x 2 sizes x 2 seeds), report in results/
	.venv/bin/snakemake --cores $(CORES)

ci-campaign: engine
	.venv/bin/snakemake --cores $(CORES) --configfile config/ci.yaml

BENCH_OUT ?= docs/measured/bench_contact.txt
BENCH_WORKDIR ?= /tmp/iceshear-bench
PROFILE_OUT ?= docs/measured/profile_shear_step.txt
PROFILE_MODELS ?= planar
PROFILE_STEPS ?= 400

bench: engine      ## benchmark, the study config/studies/bench.yaml: stock hooke/stiffness+history (constant mu) vs ours: constant mu, planar, rate-dependent, rate_state (ratios per step); stamped report results/bench/report.md, the tool's output copied to $(BENCH_OUT)
	.venv/bin/snakemake --cores $(CORES) --configfile config/studies/bench.yaml
	cp results/bench/bench_contact.txt $(BENCH_OUT)

profile: engine    ## per-function shares of $(PROFILE_STEPS) planar shear steps (perf where it counts instructions, else callgrind; a few minutes), stamped, in $(PROFILE_OUT)
	$(PY) tools/bench_contact.py --workdir $(BENCH_WORKDIR) --profile --models $(PROFILE_MODELS) --profile-steps $(PROFILE_STEPS) --out $(PROFILE_OUT)

clean-results:
	rm -rf results .snakemake
