#!/bin/sh
# inputs/lib/checks.sh -- the deck checks behind inputs/lib/checks.in (LIGGGHTS has no string
# comparison and no file test, so the decks ask this script; run by `shell`, never by hand).
#
#   sh checks.sh values OUT DECK name=value ...   every value of vars.in, paths, seed range,
#                                                 models; the engine key; pack: the record to write
#   sh checks.sh match  OUT DECK name=value ...   shear: the packing and the checkpoint it would
#                                                 continue were made with the same variables
#
# OUT is a LIGGGHTS include written here (atomically) and read by the deck right after:
#   pass: `shell rm OUT`, `variable engine_key string <key>`, `variable check_made string <dirs>`
#   fail: `shell rm OUT`, `shell rmdir <dirs the checks created>`, `echo none`, `print "ERROR: ..."`, `quit`
# so a failed check ends the deck with one ERROR line and exit code 1 before anything is read,
# written or run, and leaves no new files or directories behind. The messages are listed in
# docs/decks.md ("Checks").
set -u
mode=$1 out=$2 deck=$3
shift 3
. "$(dirname "$0")/checks_common.sh"
read_values "$@"

# ---- output: the verdict include, in the deck's output directory ---------------------------
created=""
[ "$mode" = match ] && [ "$(get made)" != - ] && created=$(get made | tr ',' ' ')  # made by the values stage
open_verdict

# ---- value tests (isnum isint cmp need: checks_common.sh) ----------------------------------
needint() {  # needint NAME MIN TEXT
  x=$(get "$1")
  { isint "$x" && cmp "$x" ">=" "$2"; } || fail "$1 = '$x' is not allowed (allowed: $3)"
}
root=$(get root)
lib=$root/inputs/lib
recval() { awk -v k="$2" '$1=="variable" && $2==k {print $4; exit}' "$1"; }   # recval FILE NAME
# dt_stable MASS NSPH T SOURCE: dt within the pipeline's stability estimate (analysis/config.py
# stable_dt, docs/pipeline.md "Cross-value checks" 1): dt <= dt_safety x dt_c, dt_c = 2/omega x
# (sqrt(1+zeta^2) - zeta), omega = sqrt(k/m*), k = max(kn_pa, kt_pa) x thickness, m* = mass/spheres/2
dt_stable() {
  r=$(awk -v dt="$(get dt)" -v f="$(get dt_safety)" -v kn="$(get kn_pa)" -v kt="$(get kt_pa)" -v z="$(get zeta)" \
          -v m="$1" -v ns="$2" -v t="$3" 'BEGIN{
    k = (kn > kt ? kn : kt) * t; mr = m / ns / 2; w = sqrt(k / mr); dtc = 2 / w * (sqrt(1 + z * z) - z)
    e = exp(log(10) * (int(log(f * dtc) / log(10) + 100) - 100 - 3))   # the bound rounded down to 4 digits
    printf "%d %.4g %.4g %.4g %.4g", (dt + 0 <= f * dtc * (1 + 1e-9)), int(f * dtc / e) * e, dtc, k, mr }')
  set -- $r "$4"
  [ "$1" = 1 ] || fail "dt = $(get dt) is out of range (allowed: dt <= $2 s = dt_safety ($(get dt_safety)) x dt_c, the contact's stability limit: dt_c = 2/omega x (sqrt(1+zeta^2) - zeta) = $3 s, omega = sqrt(k/m*) with k = max(kn_pa, kt_pa) x blk_t = $4 N/m, m* = blk_mass / blk_nsph / 2 = $5 kg ($6), zeta = $(get zeta); a larger dt loses the blocks: give -var dt $2 or less; docs/pipeline.md)"
}

# ---- the engine that runs this deck and its build key --------------------------------------
# engine/build.sh installs <prefix>/bin/ENGINE_KEY next to bin/liggghts (and lib/libliggghts.so);
# the running binary is found from /proc, so a hand user gets the key without typing it and a
# packing made by another binary (Debian's, an older build) is told apart.
engine_proc      # exe, so (checks_common.sh)
engine_key() {
  for f in ${so:+"$(dirname "$so")/../bin/ENGINE_KEY"} "$(dirname "${exe:-/}")/ENGINE_KEY"; do
    [ -r "$f" ] && { head -n 1 "$f"; return; }
  done
  printf 'none:%s' "${exe:-unknown}"
}

if [ "$mode" = values ]; then
  # a misspelled -var (szie) is refused first: the run would go on with the default
  unknown_vars "$root/inputs/$deck.in" "$lib"/*.in
  # size: a template family under inputs/templates/<size>_n<nres>_r<ratio>
  sizes=$(ls -d "$root"/inputs/templates/*_n*_r* 2>/dev/null | sed 's|.*/||; s|_n[^_]*_r.*||' | sort -u | tr '\n' ' ')
  size=$(get size)
  needint nres 1 "an integer >= 1: spheres along the short side"
  need ratio ">" 0 "a number > 0: sphere diameter / spacing"
  tdir=$(get tdir)
  # any size name goes with templates of its own (-var tdir DIR, as the pipeline gives for config sizes)
  if [ ! -r "$tdir/info.in" ] || [ ! -r "$tdir/templates.in" ]; then
    case " $sizes" in *" $size "*) ;; *) fail "size = $size is not a block size (allowed: ${sizes% }; or -var tdir DIR with templates made by tools/make_templates.py)";; esac
    have=$(ls -d "$root"/inputs/templates/"${size}"_n*_r* 2>/dev/null | sed 's|.*/||' | tr '\n' ' ')
    fail "no block templates in tdir = $tdir (size=$size nres=$(get nres) ratio=$(get ratio); available: ${have% }; make others with tools/make_templates.py)"
  fi
  # seed: 1..N of inputs/lib/seeds.in
  nseed=$(grep -o 'seed} == [0-9]*' "$lib/seeds.in" | awk '{if ($3>m) m=$3} END{print m+0}')
  x=$(get seed)
  { isint "$x" && cmp "$x" ">=" 1 && cmp "$x" "<=" "$nseed"; } ||
    fail "seed = $x is out of range (allowed: an integer 1..$nseed, inputs/lib/seeds.in)"
  # contact models: our whitelisted combinations (engine/user.whitelist) + stock hooke/stiffness+history
  models=$( { echo "GRAN_MODEL(HOOKE_STIFFNESS, TANGENTIAL_HISTORY,"; cat "$root/engine/user.whitelist" 2>/dev/null; } |
    sed -n 's/^GRAN_MODEL( *\([A-Z_]*\), *TANGENTIAL_\([A-Z_]*\),.*/\1+\2/p' |
    tr 'A-Z' 'a-z' | sed 's/^hooke_stiffness/hooke\/stiffness/' | sort -u | tr '\n' ' ')
  nm=$(get normal_model) tm=$(get tangential_model)
  case " $models" in *" $nm+$tm "*) ;; *)
    fail "normal_model/tangential_model = $nm + $tm is not a combination we build (allowed: ${models% })";; esac
  ts=$(get tangential_shear) convert=0
  case " $models" in *" $nm+$ts "*) ;; *)
    fail "normal_model/tangential_shear = $nm + $ts is not a combination we build (allowed: ${models% })";; esac
  [ "$ts" = "$tm" ] || convert=1
  x=$(get energy)
  case "$x" in 0|1) ;; *) fail "energy = $x is not allowed (allowed: 0 = no fix contact/energy, 1 = fix contact/energy)";; esac
  # block model: the templates in tdir must be of it, and the engine must build it
  bm=$(get block_model)
  case "$bm" in clump|superquadric) ;; *)
    fail "block_model = $bm is not allowed (allowed: clump = multisphere clumps, superquadric = flat-faced superquadric blocks; inputs/lib/block_<model>.in)";; esac
  tmodel=$(template_model "$tdir")
  [ "$tmodel" = "$bm" ] || fail "block_model = $bm, but tdir = $tdir holds $tmodel templates (superquadric ones: tools/make_templates.py --block-model superquadric; or -var block_model $tmodel)"
  if [ "$bm" = superquadric ]; then
    engine_has_superquadric || fail "block_model = superquadric needs the superquadric engine build (bin/liggghts-superquadric, made by bash engine/build.sh superquadric); this engine (${exe:-unknown}) has no superquadric atom style"
    need sq_spin ">=" 0 "a number >= 0 (rad/s)"
    x=$(get sq_rolling)
    case "$x" in face|off) ;; *) fail "sq_rolling = $x is not allowed (allowed: face = the flat face's moment, off = a single contact point)";; esac
  fi
  x=$(get integrator)
  case "$x" in planar) ms_style=multisphere/planar;; multisphere) ms_style=multisphere;; *)
    fail "integrator = $x is not allowed (allowed: planar = fix multisphere/planar, multisphere = stock fix multisphere)";; esac
  # numbers that must be positive (or non-negative) and their relations
  for n in L H y_split phi_est ins_factor sigma_n rho g dt kn_pa kt_pa plastic_pa v_low v_high flange zwall \
           ke_block settle_max t_ramp consol_max v_shear d_shear ts_dt dump_dt ckpt_dt thermo_dt; do
    need "$n" ">" 0 "a number > 0"
  done
  for n in zeta mu_pack lid_gap t_consol recon_min t_vramp hist_win; do need "$n" ">=" 0 "a number >= 0"; done
  need recon_max ">" 0 "a number > 0"
  need recon_max ">=" "$(get recon_min)" "recon_max >= recon_min = $(get recon_min)"
  x=$(get hist_pairs)
  case "$x" in yes|no) ;; *) fail "hist_pairs = $x is not allowed (allowed: yes = also the block-pair histogram, no = sphere contacts only)";; esac
  x=$(get tdamp)
  case "$x" in on|off) ;; *) fail "tdamp = $x is not allowed (allowed: on = tangential dashpot of sticking contacts, off = none)";; esac
  x=$(get recon)
  case "$x" in 0|1) ;; *) fail "recon = $x is not allowed (allowed: 0 = shear the packing as it is, 1 = re-consolidate it with this case's friction first)";; esac
  needint check_every 1 "an integer >= 1 (steps)"
  needint hist_every 1 "an integer >= 1 (steps)"
  need y_split "<" "$(get H)" "0 < y_split < H = $(get H)"
  need phi_est "<=" 1 "0 < phi_est <= 1"
  need v_high ">" "$(get v_low)" "v_high > v_low = $(get v_low)"
  need lid_gap "<" "$(awk -v l="$(get L)" 'BEGIN{print l/2}')" "0 <= lid_gap < L/2"
  need ts_dt ">=" "$(get dt)" "ts_dt >= dt = $(get dt)"
  if [ "$deck" = shear ]; then
    mus=$(ls "$lib"/friction_*.in 2>/dev/null | sed 's|.*/friction_||; s|\.in$||' | sort | tr '\n' ' ')
    mu=$(get mu)
    case " $mus" in *" $mu "*) ;; *) fail "mu = $mu is not a friction case (allowed: ${mus% }; custom takes -var mu_slow A -var mu_fast B)";; esac
    need flange ">" "$(get d_shear)" "flange > d_shear = $(get d_shear), the shear displacement"
    pd=$(get pack_dir)
    [ -d "$pd" ] || fail "pack_dir = $pd does not exist (make the packing first: inputs/pack.in with the same size, seed, geometry and -var pack_dir $pd)"
    [ -r "$pd/pack.restart" ] || fail "pack_dir = $pd has no readable pack.restart (the packing did not finish, or is not readable; run inputs/pack.in again)"
    [ -r "$pd/pack_vars.in" ] || fail "pack_dir = $pd has no readable pack_vars.in (the record of the packing variables: the packing did not finish or predates it; run inputs/pack.in again)"
  fi
  # the time step: the packing's blocks (the shear: the mass, spheres and thickness the packing recorded;
  # a record without pack_blk_mass predates it: the template's), this run's stiffness and damping
  need dt_safety ">" 0 "0 < dt_safety <= 1: the fraction of the critical time step dt_c allowed (config numerics.dt_safety)"
  need dt_safety "<=" 1 "0 < dt_safety <= 1: the fraction of the critical time step dt_c allowed (config numerics.dt_safety)"
  m=$(recval "$tdir/info.in" blk_mass) ns=$(recval "$tdir/info.in" blk_nsph) t=$(recval "$tdir/info.in" blk_t)
  src="$tdir/info.in"
  if [ "$deck" = shear ]; then
    rec=$pd/pack_vars.in
    x=$(recval "$rec" pack_blk_mass); [ -n "$x" ] && m=$x
    x=$(recval "$rec" pack_blk_nsph); [ -n "$x" ] && ns=$x
    x=$(recval "$rec" pack_blk_t); [ -n "$x" ] && t=$x
    src="the packing's $rec"
  fi
  dt_stable "$m" "$ns" "$t" "$src"
  key=$(engine_key)
  if [ "$deck" = pack ]; then
    # the record of this packing, in the staging folder <pack_dir>/.partial of this run (pack.in writes
    # its outputs there and lib/commit_pack.sh moves them, the record last, into <pack_dir> at the end)
    rm -rf "$outdir/.partial" && mkdir -p "$outdir/.partial" || fail "cannot make the staging folder $outdir/.partial"
    {
      echo "# inputs/pack.in: what this packing was made with (inputs/shear.in compares; docs/decks.md)"
      for n in size nres ratio tdir seed L H y_split ins_factor flange lid_gap zwall normal_model tangential_model; do
        echo "variable pack_$n string $(get "$n")"
      done
      awk '$1=="variable" && $2 ~ /^blk_(a|b|d|t|nsph|mass)$/ {print "variable pack_" $2 " string " $4}' "$tdir/info.in"
      # superquadric packings also record their contact moment model (it sets the restart's history layout)
      [ "$bm" = superquadric ] && echo "variable pack_sq_rolling string $(get sq_rolling)"
      echo "variable pack_engine_key string $key"
    } > "$outdir/.partial/pack_vars.in"
  fi
  made=$(printf '%s' "$created" | tr ' ' ',')
  verdict "shell rm $out
variable engine_key string $key
variable check_made string ${made:--}
variable convert_pack string $convert
variable ms_style string $ms_style"
  exit 0
fi

# ---- match (shear): packing record, checkpoint record --------------------------------------
[ "$mode" = match ] || fail "checks.sh: unknown mode $mode"
same() {  # same A B: equal as numbers (1e-9 relative) when both are numbers, else as strings
  if isnum "$1" && isnum "$2"; then
    awk -v a="$1" -v b="$2" 'BEGIN{d=a-b; if (d<0) d=-d; m=(a<0?-a:a); if ((b<0?-b:b)>m) m=(b<0?-b:b); exit !(d<=1e-9*m)}'
  else [ "$1" = "$2" ]; fi
}
for n in mu_slow mu_fast; do need "$n" ">=" 0 "a friction coefficient >= 0"; done
pd=$(get pack_dir)
rec=$pd/pack_vars.in
eval "$(awk '$1=="variable" && $2 ~ /^blk_(a|b|d|t|nsph)$/ {print "v_" $2 "=" $4}' "$(get tdir)/info.in")"
v_engine_key=$(get engine_key)
SQV=
[ "$(template_model "$(get tdir)")" = superquadric ] && SQV=sq_rolling
for n in size nres ratio seed L H y_split ins_factor flange lid_gap zwall normal_model tangential_model \
         blk_a blk_b blk_d blk_t blk_nsph engine_key $SQV; do
  a=$(recval "$rec" "pack_$n") b=$(get "$n")
  same "$a" "$b" || fail "packing $pd was made with $n=$a, this shear has $n=$b (pack and shear must share size, template, seed, geometry, contact model and engine; see $rec)"
done
# the run variables a checkpoint must share to be continued (d_shear may grow; output cadence may change)
RUNV="size nres ratio seed L H y_split ins_factor flange lid_gap zwall normal_model tangential_model blk_a blk_b blk_d
      blk_t blk_nsph engine_key pack_dir mu mu_slow mu_fast v_low v_high v_shear dt sigma_n rho g zeta kn_pa kt_pa
      plastic_pa tdamp energy ts_dt hist_every recon recon_min recon_max t_vramp tangential_shear rs_mu0 rs_A rs_B rs_V0
      rs_Dc rs_tc rs_law rs_mu_max rs_v_init $SQV"
v_pack_dir=$(cd "$pd" && pwd -P)
rd=$(get run_dir)
rv=$rd/restart/run_vars.in
if grep -qs '^variable resume_flag equal 1' "$rd/restart/resume.in"; then
  [ -r "$rv" ] || fail "run_dir = $rd has a checkpoint without a record of its variables (restart/run_vars.in): refusing to continue it; delete $rd to start over"
  for n in $RUNV; do
    a=$(recval "$rv" "run_$n") b=$(get "$n")
    same "$a" "$b" || fail "checkpoint $rd/restart was written with $n=$a, this run has $n=$b: refusing to continue it (give the same variables, or delete $rd to start over)"
  done
else
  mkdir -p "$rd/restart"
  { echo "# inputs/shear.in: the variables of the run its checkpoints belong to (checked on resume; docs/decks.md)"
    for n in $RUNV; do echo "variable run_$n string $(get "$n")"; done
  } > "$rv.tmp.$$" && mv -f "$rv.tmp.$$" "$rv"
fi
verdict "shell rm $out"
exit 0
