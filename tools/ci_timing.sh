#!/usr/bin/env bash
# What CI costs: `.ci/run` from a fresh clone of this repository's HEAD, as CI runs it, with a PATH whose
# python3 is the system's (not our venv) and, unless --warm, an empty engine cache and ccache (both
# engine builds cold). Writes a stamped record (commit, date, machine, load at start and end, wall and
# CPU time, the engine builds' compile times, pytest's summary line, exit status) to OUT and keeps the
# whole log in /tmp (its path is in the record).
#
#   bash tools/ci_timing.sh docs/measured/ci_run.txt           # cold builds (the issue-28 measure)
#   bash tools/ci_timing.sh --warm /tmp/ci_warm.txt            # the engine cache of this machine
#
# Wall time is a figure only on an idle machine: the record carries the load so a reader can judge.
set -euo pipefail

warm=0
if [ "${1:-}" = "--warm" ]; then warm=1; shift; fi
[ $# -eq 1 ] || { echo "usage: bash tools/ci_timing.sh [--warm] OUT" >&2; exit 2; }
out=$(realpath -m "$1")
repo=$(cd "$(dirname "$0")/.." && pwd)
commit=$(git -C "$repo" rev-parse HEAD)
dirty=$(git -C "$repo" status --porcelain --untracked-files=no | head -1)
[ -z "$dirty" ] || echo "tools/ci_timing.sh: note: the work tree differs from HEAD; the clone is of HEAD ($commit)" >&2

work=$(mktemp -d /tmp/iceshear-ci-timing.XXXXXX)
log="$work.log"
git clone -q "$repo" "$work/repo"
git -C "$work/repo" checkout -q "$commit"
cache_env=()
if [ $warm = 0 ]; then cache_env=(ICESHEAR_CACHE="$work/cache"); fi

load0=$(cat /proc/loadavg)
t0=$(date +%s.%N)
set +e
( cd "$work/repo" && env -i HOME="$HOME" PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    LANG=C.UTF-8 "${cache_env[@]}" bash -c 'time -p bash .ci/run' ) > "$log" 2>&1
rc=$?
set -e
t1=$(date +%s.%N)
load1=$(cat /proc/loadavg)

# bash's `time -p` lines (real/user/sys of .ci/run and all it started)
user=$(awk '/^user /{print $2}' "$log" | tail -1)
sys=$(awk '/^sys /{print $2}' "$log" | tail -1)
wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.0f", b-a}')
cpu=$(awk -v u="${user:-0}" -v s="${sys:-0}" 'BEGIN{printf "%.0f", u+s}')
summary=$(grep -E '^[0-9]+ (passed|failed)|^=+ .*(passed|failed).* =+$| passed.* in [0-9.]+s' "$log" | tail -1 || true)
{
  echo "# command: bash tools/ci_timing.sh$([ $warm = 1 ] && echo ' --warm') $1"
  echo "# date (UTC): $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "# commit: $commit"
  echo "# machine: $(uname -srm), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), nproc $(nproc)"
  echo "# load (/proc/loadavg) at start: $load0"
  echo "# load (/proc/loadavg) at end:   $load1"
  echo "# engine cache: $([ $warm = 1 ] && echo "this machine's (${ICESHEAR_CACHE:-$HOME/.cache/iceshear})" || echo 'empty (ICESHEAR_CACHE in the clone'"'"'s temp dir: both builds cold, ccache empty)')"
  echo "# exit status: $rc"
  echo "# log: $log"
  echo
  echo "wall time of .ci/run [s]: $wall"
  echo "CPU time of .ci/run and its children (user + sys) [s]: $cpu"
  grep -E '^\[engine( superquadric)?\] (compiled in|up to date)' "$log" | sed 's/^/engine: /' || true
  echo "pytest: ${summary:-no summary line (see the log)}"
} > "$out"
cat "$out"
rm -rf "$work"
exit $rc
