#!/bin/sh
# inputs/roughness/checks.sh OUT name=value ... -- the checks of inputs/roughness/drag.in, before it reads
# or writes anything (LIGGGHTS has no string or file tests). Writes the include OUT (atomically) that the
# deck reads next: pass = `shell rm OUT`; fail = remove OUT and the folders made here, one line
# `ERROR: <name> = <value> ... (allowed: ...)`, `quit` (exit code 1), as inputs/lib/checks.sh does.
set -u
out=$1
shift
for kv in "$@"; do
  case "$kv" in *=*) ;; *) continue ;; esac
  k=${kv%%=*}
  case "$k" in *[!A-Za-z0-9_]*|'') continue ;; esac
  eval "v_$k=\${kv#*=}"
done
get() { eval "printf '%s' \"\${v_$1-}\""; }
outdir=$(dirname "$out")
created=""
d=$outdir
while [ ! -d "$d" ]; do created="$created $d"; d=$(dirname "$d"); done
mkdir -p "$outdir" 2>/dev/null || { echo "checks.sh: cannot create $outdir" >&2; exit 1; }
verdict() { printf '%s\n' "$1" > "$out.tmp.$$" && mv -f "$out.tmp.$$" "$out"; }
fail() {
  msg=$(printf '%s' "$*" | tr '"#$' "'  ")
  body="shell rm $out"
  [ -n "$created" ] && body="$body
shell rmdir$created"
  verdict "$body
echo none
print \"ERROR: $msg\"
quit"
  exit 0
}
isnum() { printf '%s' "$1" | grep -Eq '^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$'; }
isint() { printf '%s' "$1" | grep -Eq '^[+]?[0-9]+$'; }
cmp() { awk -v a="$1" -v b="$3" "BEGIN{exit !((a+0) $2 (b+0))}"; }
need() {  # need NAME OP BOUND TEXT
  x=$(get "$1")
  isnum "$x" || fail "$1 = '$x' is not a number (allowed: $4)"
  cmp "$x" "$2" "$3" || fail "$1 = $x is out of range (allowed: $4)"
}
root=$(get root)
here=$root/inputs/roughness
bm=$(get block_model)
[ -f "$here/model_$bm.in" ] || fail "block_model = $bm is not a block model (allowed: $(cd "$here" && ls model_*.in 2>/dev/null | sed 's/^model_//; s/\.in$//' | tr '\n' ' ')= a file inputs/roughness/model_NAME.in)"
case "$(get bed)" in fixed|free|none) ;; *) fail "bed = $(get bed) is not allowed (allowed: fixed free none)" ;; esac
case "$(get rotate)" in 0|1) ;; *) fail "rotate = $(get rotate) is not allowed (allowed: 0 = the dragged block keeps its orientation, 1 = free to rotate)" ;; esac
if [ "$bm" = clump ]; then
  t=$(get tdir)
  { [ -f "$t/info.in" ] && [ -f "$t/rot00.txt" ]; } || fail "tdir = $t has no block template (info.in, rot00.txt; allowed: a folder written by tools/make_templates.py)"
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
