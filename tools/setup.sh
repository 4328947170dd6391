#!/usr/bin/env bash
# Set up everything iceshear needs on a Debian 12 machine (run as root), then run a target.
#
#   bash tools/setup.sh campaign   # set up, build the engine, run the paper campaign
#   bash tools/setup.sh test       # set up, build the engine, run the test suite
#   bash tools/setup.sh            # set up and build the engine only
#
# Installs: Debian packages (compilers, cmake, ccache, Open MPI, Python venv support, the
# stock `liggghts` binary used as a reference in tests; for `test` also munge and slurm-wlm for
# the slurm tier), a `deb-src` entry so that `apt-get source liggghts` works, the Python
# environment .venv/ from requirements.txt with this repository installed editable
# (pyproject.toml), and our engine (engine/build.sh, cached in ~/.cache/iceshear).
set -euo pipefail
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$REPO"
target=${1:-engine}
case "$target" in campaign|test|engine|bench) ;; *)
  echo "tools/setup.sh: unknown target '$target' (allowed: campaign, test, engine, bench)" >&2; exit 2;;
esac

say() { echo "[setup] $*"; }

# ---- Debian packages -------------------------------------------------------------------
PKGS=(build-essential make cmake ccache patch xz-utils dpkg-dev libopenmpi-dev openmpi-bin
      python3 python3-venv python3-dev liggghts)
# the test suite's slurm tier starts a single-node SLURM cluster (tools/slurm-local.sh)
if [ "$target" = test ]; then PKGS+=(munge slurm-wlm); fi
missing=()
for p in "${PKGS[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
SRC_LIST=/etc/apt/sources.list.d/iceshear-deb-src.sources
need_update=0
if ! grep -rqs "^Types:.*deb-src" /etc/apt/sources.list.d/ && ! grep -qs "^deb-src" /etc/apt/sources.list; then
  [ "$(id -u)" = 0 ] || { echo "tools/setup.sh: need root to add a deb-src entry (apt-get source liggghts)" >&2; exit 1; }
  say "adding deb-src entry $SRC_LIST"
  cat > "$SRC_LIST" <<'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  need_update=1
fi
if [ ${#missing[@]} -gt 0 ] || [ $need_update = 1 ]; then
  [ "$(id -u)" = 0 ] || { echo "tools/setup.sh: need root to install: ${missing[*]}" >&2; exit 1; }
  say "apt-get update"
  apt-get update -q >/dev/null
  if [ ${#missing[@]} -gt 0 ]; then
    say "apt-get install ${missing[*]}"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null
  fi
fi

# ---- Python environment ----------------------------------------------------------------
# Debian's python3 (3.11 on bookworm) unless a python3 earlier on PATH is preferred.
PY=${ICESHEAR_PYTHON:-python3}
req_hash=$(cat requirements.txt pyproject.toml | sha256sum | cut -c1-16)
if [ ! -x .venv/bin/python ] || [ "$(cat .venv/.req-hash 2>/dev/null)" != "$req_hash" ]; then
  say "creating .venv from requirements.txt (pinned) and pyproject.toml (the iceshear package, editable)"
  rm -rf .venv
  "$PY" -m venv .venv
  .venv/bin/pip install -q --upgrade pip >/dev/null
  .venv/bin/pip install -q -r requirements.txt
  # analysis/ and engine/python/iceshear_engine as the installed package `iceshear` (console script `iceshear`)
  .venv/bin/pip install -q --no-deps -e .
  echo "$req_hash" > .venv/.req-hash
fi

# ---- engine ----------------------------------------------------------------------------
bash engine/build.sh

case "$target" in
  engine) say "engine ready: bin/liggghts" ;;
  test) exec make test ;;
  campaign) exec make campaign ;;
  bench) exec make bench ;;
esac
