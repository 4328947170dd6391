#!/bin/sh
# inputs/lib/commit_pack.sh PACK_DIR STAGE -- move the whole packing that inputs/pack.in made in STAGE
# (<pack_dir>/.partial) into PACK_DIR, replacing an earlier packing there; run by pack.in after its
# write_restart (never by hand). The record pack_vars.in is removed first and moved last, so PACK_DIR
# is at every moment the earlier packing, or unfinished (no pack_vars.in: shear.in refuses it, a new
# pack.in run makes it whole), or the new packing; a failed or killed run before this point leaves the
# earlier packing byte-identical (docs/decks.md, "Records").
set -eu
d=$1 s=$2
[ -s "$s/pack.restart" ] && [ -r "$s/pack_vars.in" ] && [ -r "$s/pack_info.csv" ] ||
  { echo "commit_pack.sh: $s holds no whole packing" >&2; exit 1; }
rm -f "$d/pack_vars.in"
mv -f "$s/pack.restart" "$s/pack_info.csv" "$d/"
for sub in dump walls; do
  rm -rf "$d/$sub"
  mv "$s/$sub" "$d/$sub"
done
mv -f "$s/pack_vars.in" "$d/pack_vars.in"
rm -rf "$s"
