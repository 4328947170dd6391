# inputs/lib/checks_common.sh -- the machinery of the deck checks, sourced by inputs/lib/checks.sh and
# inputs/roughness/checks.sh (never run by itself):
#   read_values name=value ...  every argument NAME=VALUE into v_NAME (other words skipped); get NAME
#   open_verdict                 make OUT's folder ($out), adding the folders it creates to $created
#   verdict TEXT                 write OUT atomically;  fail MESSAGE: the failing include, exit 0
#   isnum isint cmp need         value tests
#   engine_proc                  exe (the running engine) and so (its libliggghts.so), from /proc
#   engine_has_superquadric      true if that engine is the superquadric build
#   template_model DIR           the block model of the templates in DIR: superquadric | clump
#   unknown_vars FILE...         fail on a -var NAME of the engine's command line that no FILE defines
# The failing include removes OUT and the folders in $created, echoes nothing more, prints one line
# "ERROR: <message>" and quits, so the deck ends with exit code 1 before it reads or writes anything.
read_values() {
  for kv in "$@"; do
    case "$kv" in *=*) ;; *) continue ;; esac
    k=${kv%%=*}
    case "$k" in *[!A-Za-z0-9_]*|'') continue ;; esac
    eval "v_$k=\${kv#*=}"
  done
}
get() { eval "printf '%s' \"\${v_$1-}\""; }
open_verdict() {
  outdir=$(dirname "$out")
  d=$outdir
  while [ ! -d "$d" ]; do created="$created $d"; d=$(dirname "$d"); done
  mkdir -p "$outdir" 2>/dev/null || {
    # cannot even write the verdict: the deck's own include of OUT then fails with the path
    echo "checks.sh: cannot create $outdir" >&2; exit 1; }
}
verdict() {  # verdict "lines..." -> OUT, atomically
  printf '%s\n' "$1" > "$out.tmp.$$" && mv -f "$out.tmp.$$" "$out"
}
fail() {
  msg=$(printf '%s' "$*" | tr '"#$' "'  ")
  body="shell rm $out"
  [ -n "$created" ] && body="$body
shell rmdir$created"
  # echo none: the ERROR line is also the last line of the log (not the echoed `quit`)
  verdict "$body
echo none
print \"ERROR: $msg\"
quit"
  exit 0
}
isnum() { printf '%s' "$1" | grep -Eq '^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$'; }
isint() { printf '%s' "$1" | grep -Eq '^[+]?[0-9]+$'; }
cmp() { awk -v a="$1" -v b="$3" "BEGIN{exit !((a+0) $2 (b+0))}"; }
need() {  # need NAME OP BOUND TEXT : NAME must be a number with NAME OP BOUND
  x=$(get "$1")
  isnum "$x" || fail "$1 = '$x' is not a number (allowed: $4)"
  cmp "$x" "$2" "$3" || fail "$1 = $x is out of range (allowed: $4)"
}

# the running engine: the first ancestor that is not a shell, and its libliggghts.so if it loaded one
# (a run from the Python API)
engine_proc() {
  pid=$PPID exe=
  while [ "$pid" -gt 1 ] 2>/dev/null; do
    exe=$(readlink "/proc/$pid/exe" 2>/dev/null) || break
    case "${exe##*/}" in sh|dash|bash|busybox) pid=$(awk '/^PPid:/{print $2}' "/proc/$pid/status");;
      *) break ;; esac
  done
  so=$(grep -o '/[^ ]*/libliggghts\.so[^ ]*' "/proc/$pid/maps" 2>/dev/null | head -n 1)
}
# the superquadric build (engine/build.sh superquadric) has our fix planar/constraint compiled in
engine_has_superquadric() { grep -aqs 'planar/constraint' ${so:+"$so"} "${exe:-/nonexistent}"; }
# a superquadric template's info.in sets blk_n (the blockiness), a clump one's not
template_model() { if grep -qs '^variable blk_n ' "$1/info.in"; then echo superquadric; else echo clump; fi; }
# -var NAME on the command line of that engine (a LIGGGHTS binary; a run from the Python API has its
# variables in the library call, not on a command line: nothing to read); one name a line
cmdline_vars() {
  case "${exe##*/}" in *liggghts*|lmp*) ;; *) return 0 ;; esac
  tr '\0' '\n' < "/proc/$pid/cmdline" 2>/dev/null | awk 'p {print; p = 0; next} $0 == "-var" || $0 == "-v" {p = 1}'
}
# unknown_vars FILE...: every -var NAME must be a variable the deck defines as `variable NAME index`
# (the style -var sets; a name no file defines would be silently ignored), else fail naming the closest
unknown_vars() {
  known=$(awk '$1 == "variable" && $3 == "index" {print $2}' "$@" | sort -u)
  for n in $(cmdline_vars); do
    printf '%s\n' "$known" | grep -qx -- "$n" && continue
    best=$(printf '%s\n' "$known" | awk -v w="$n" '
      function lev(a, b,   i, j, la, lb, d, c) {   # Levenshtein distance
        la = length(a); lb = length(b)
        for (i = 0; i <= la; i++) d[i, 0] = i
        for (j = 0; j <= lb; j++) d[0, j] = j
        for (i = 1; i <= la; i++) for (j = 1; j <= lb; j++) {
          c = d[i-1, j-1] + (substr(a, i, 1) != substr(b, j, 1))
          if (d[i-1, j] + 1 < c) c = d[i-1, j] + 1
          if (d[i, j-1] + 1 < c) c = d[i, j-1] + 1
          d[i, j] = c }
        return d[la, lb] }
      NF { x = lev(tolower(w), tolower($1)); if (best == "" || x < bd) { best = $1; bd = x } }
      END { print best }')
    fail "-var $n is not a variable of inputs/$deck.in (it would be ignored; did you mean $best? the variables and their defaults: inputs/lib/vars.in, docs/decks.md)"
  done
}
