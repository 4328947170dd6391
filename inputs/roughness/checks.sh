#!/bin/sh
# inputs/roughness/checks.sh OUT name=value ... -- the checks of inputs/roughness/drag.in, before it reads
# or writes anything (LIGGGHTS has no string or file tests). Writes the include OUT (atomically) that the
# deck reads next: pass = `shell rm OUT`; fail = remove OUT and the folders made here, one line
# `ERROR: <name> = <value> ... (allowed: ...)`, `quit` (exit code 1), as inputs/lib/checks.sh does.
set -u
out=$1
shift
. "$(dirname "$0")/../lib/checks_common.sh"
read_values "$@"
created=""
open_verdict
root=$(get root)
here=$root/inputs/roughness
bm=$(get block_model)
[ -f "$here/model_$bm.in" ] || fail "block_model = $bm is not a block model (allowed: $(cd "$here" && ls model_*.in 2>/dev/null | sed 's/^model_//; s/\.in$//' | tr '\n' ' ')= a file inputs/roughness/model_NAME.in)"
case "$(get bed)" in fixed|free|none) ;; *) fail "bed = $(get bed) is not allowed (allowed: fixed free none)" ;; esac
case "$(get rotate)" in 0|1) ;; *) fail "rotate = $(get rotate) is not allowed (allowed: 0 = the dragged block keeps its orientation, 1 = free to rotate)" ;; esac
t=$(get tdir)
# a superquadric template's info.in sets blk_n (the blockiness); a clump template's does not
sq_tmpl() { [ -f "$t/info.in" ] && grep -Eq '^[[:space:]]*variable[[:space:]]+blk_n[[:space:]]' "$t/info.in"; }
if [ "$bm" = clump ]; then
  sq_tmpl && fail "tdir = $t is a superquadric template (its info.in sets blk_n), not a clump one (allowed: -var block_model superquadric for it, or a clump folder of tools/make_templates.py)"
  { [ -f "$t/info.in" ] && [ -f "$t/rot00.txt" ]; } || fail "tdir = $t has no block template (info.in, rot00.txt; allowed: a folder written by tools/make_templates.py)"
fi
if [ "$bm" = superquadric ]; then
  sq_tmpl || fail "tdir = $t has no superquadric block template (info.in with blk_n; allowed: a folder written by tools/make_templates.py --block-model superquadric)"
  # the engine running this deck: the first ancestor process that is not a shell (Linux /proc; where
  # there is none the check is skipped and the engine's own error on atom_style superquadric stands)
  exe="" p=$PPID i=0
  while [ "$i" -lt 6 ] && [ "${p:-1}" -gt 1 ] && [ -r "/proc/$p/status" ]; do
    e=$(readlink "/proc/$p/exe" 2>/dev/null) || break
    case "${e##*/}" in sh|dash|bash|busybox|ash|ksh|zsh) ;; *) exe=$e; break ;; esac
    p=$(awk '/^PPid:/ { print $2 }' "/proc/$p/status")
    i=$((i + 1))
  done
  if [ -n "$exe" ]; then
    "$exe" -log none -h 2>/dev/null | sed -n '/Atom styles:/,/Integrate styles:/p' | grep -qw superquadric ||
      fail "block_model = superquadric needs an engine with atom style superquadric, and $exe has none (allowed: bin/liggghts-superquadric, built by bash engine/build.sh superquadric)"
  fi
  case "$(get normal_model)+$(get tangential_model)" in
    evp+rate_dependent|evp+history) ;;
    *) fail "normal_model/tangential_model = $(get normal_model) + $(get tangential_model) is not allowed for block_model superquadric (allowed: evp+rate_dependent evp+history: the combinations built with rolling_friction face, engine/superquadric.whitelist)" ;;
  esac
fi
for k in sigma_n v_drag d_drag t_load dt kn_pa kt_pa plastic_pa rho k_drive_pa gap_bed ts_dt; do need "$k" ">" 0 "a number > 0"; done
for k in mu zeta; do need "$k" ">=" 0 "a number >= 0"; done
need zeta "<=" 1 "0 <= zeta <= 1"
need ts_dt ">=" "$(get dt)" "ts_dt >= dt = $(get dt)"
x=$(get nbed); isint "$x" || fail "nbed = '$x' is not allowed (allowed: an integer >= 0, 0 = enough blocks for the drag)"
nm="$(get normal_model)+$(get tangential_model)"
case "$nm" in
  evp+rate_dependent|evp+history|hooke/stiffness+rate_dependent|hooke/stiffness+history) ;;
  *) fail "normal_model/tangential_model = $(get normal_model) + $(get tangential_model) is not allowed in the drag test (allowed: evp+rate_dependent evp+history hooke/stiffness+rate_dependent hooke/stiffness+history)" ;;
esac
verdict "shell rm $out"
