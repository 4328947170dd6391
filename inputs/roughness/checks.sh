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
tmodel=$(template_model "$t")
if [ "$bm" = clump ]; then
  [ "$tmodel" = clump ] || fail "block_model = clump, but tdir = $t holds superquadric templates (its info.in sets blk_n; clump ones: tools/make_templates.py; or -var block_model superquadric)"
  { [ -f "$t/info.in" ] && [ -f "$t/rot00.txt" ]; } || fail "tdir = $t has no block template (info.in, rot00.txt; allowed: a folder written by tools/make_templates.py)"
fi
if [ "$bm" = superquadric ]; then
  [ "$tmodel" = superquadric ] || fail "block_model = superquadric, but tdir = $t holds no superquadric templates (info.in with blk_n: tools/make_templates.py --block-model superquadric; or -var block_model clump)"
  engine_proc
  engine_has_superquadric || fail "block_model = superquadric needs the superquadric engine build (bin/liggghts-superquadric, made by bash engine/build.sh superquadric); this engine (${exe:-unknown}) has no superquadric atom style"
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
