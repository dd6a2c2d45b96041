#!/usr/bin/env bash
# Times the whole `perch simulate box --frames 300` (render, encode, write, commit) pinned to
# one core, REPEAT times (default 3), and prints each run and the median in seconds.
#   bash tests/bench/simulate_timing.sh [BUILD_DIR] [REPEAT]
set -euo pipefail
build=${1:-build}
repeat=${2:-3}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
times=()
for i in $(seq "$repeat"); do
  start=$(date +%s.%N)
  taskset -c 0 "$build/bin/perch" --log-level warning simulate box --frames 300 \
    --out "$scratch/box-$i" 2>/dev/null >/dev/null
  end=$(date +%s.%N)
  t=$(awk -v a="$start" -v b="$end" 'BEGIN {printf "%.2f", b - a}')
  times+=("$t")
  echo "run $i: $t s"
  rm -rf "$scratch/box-$i"
done
median=$(printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
echo "perch simulate box --frames 300, one core: median $median s over $repeat runs"
