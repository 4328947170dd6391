# iceshear — see README.md. `bash tools/setup.sh <target>` installs everything first;
# these targets assume that was done once.
CORES ?= 2
PY := .venv/bin/python

.PHONY: engine engine-superquadric deck-interface test test-fast test-engine test-slurm campaign ci-campaign bench clean-results

engine:            ## build (or re-link the cached) engine: bin/liggghts, lib/libliggghts.so
	bash engine/build.sh

engine-superquadric: ## the second build for flat-faced superquadric blocks: bin/liggghts-superquadric (docs/superquadric.md)
	bash engine/build.sh superquadric

deck-interface:    ## write the generated blocks of inputs/lib/vars.in, checks.in, checks.sh, docs/decks.md from analysis/params.py
	$(PY) tools/make_deck_interface.py

test: engine engine-superquadric  ## the full test suite: unit + engine + slow + campaign + slurm tiers (tests/conftest.py)
	$(PY) -m pytest -q tests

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

bench: engine      ## benchmark: stock hooke/stiffness+history (constant mu) vs ours: constant mu, planar, rate-dependent, rate_state (loop/CPU ratios)
	$(PY) tools/bench_contact.py

clean-results:
	rm -rf results .snakemake
