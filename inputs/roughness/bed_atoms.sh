#!/bin/sh
# inputs/roughness/bed_atoms.sh SPHERES X Y OUT -- write a LIGGGHTS include of `create_atoms` lines that
# place the spheres of a template file (tools/make_templates.py rot*.txt: x y z r per line, metres)
# shifted by (X, Y): one fixed bed block of inputs/roughness/model_clump.in. Run by the deck.
set -eu
awk -v x="$2" -v y="$3" '!/^#/ && NF >= 4 { printf "create_atoms 1 single %.12g %.12g 0.0 units box\n", x + $1, y + $2 }' \
    "$1" > "$4.tmp.$$"
mv -f "$4.tmp.$$" "$4"
