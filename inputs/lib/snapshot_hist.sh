#!/bin/sh
# inputs/lib/snapshot_hist.sh RUN_DIR STEP -- copy the run's cumulative histograms (histogram.csv and,
# if written, histogram_pairs.csv) to RUN_DIR/hist/<name>.<STEP>.csv, atomically (tmp + rename).
# shear.in calls it at the start of Fig. 5's steady window; analysis/readers/window.py subtracts the snapshot
# from the final histogram (docs/interfaces.md).
set -eu
d=$1
step=$2
mkdir -p "$d/hist"
for name in histogram histogram_pairs; do
  if [ -f "$d/$name.csv" ]; then
    cp "$d/$name.csv" "$d/hist/$name.$step.csv.tmp"
    mv "$d/hist/$name.$step.csv.tmp" "$d/hist/$name.$step.csv"
  fi
done
