#!/usr/bin/env bash
# Times `perch stereo LEFT RIGHT` and the StereoBM program (tests/bench/stereobm_program.cc) as
# whole processes, one after the other, REPEAT times each (default 9), and prints the medians in
# milliseconds: start-up, decoding, matching and writing, as a user meets them.
#   bash tests/bench/stereo_process_timing.sh BUILD_DIR LEFT RIGHT [REPEAT]
set -euo pipefail
build=$1
left=$2
right=$3
repeat=${4:-9}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
median() { sort -n | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
ms() {  # the wall time of "$@" in milliseconds
  local start end
  start=$(date +%s%N)
  "$@" >/dev/null 2>&1
  end=$(date +%s%N)
  echo $(((end - start) / 1000000))
}
perch=() bm=()
for _ in $(seq "$repeat"); do
  perch+=("$(ms "$build/bin/perch" stereo "$left" "$right" --out "$scratch/perch.pfm" --max-disparity 64 --window 5)")
  bm+=("$(ms "$build/bin/perch_stereobm_program" "$left" "$right" "$scratch/bm.pfm")")
done
echo "perch stereo:      median $(printf '%s\n' "${perch[@]}" | median) ms over $repeat runs"
echo "StereoBM program:  median $(printf '%s\n' "${bm[@]}" | median) ms over $repeat runs"
