#!/usr/bin/env bash
# Builds the MAVLink parser's libFuzzer target (clang, AddressSanitizer and UndefinedBehaviorSanitizer)
# and runs it: first every input in tests/fuzz/regressions/mavlink (each a crash found once, kept
# as a regression test), then new inputs for SECONDS seconds from a seed corpus of valid frames.
#
#   bash tests/fuzz/run_mavlink_fuzz.sh SECONDS WORK_DIR
#
# Prints libFuzzer's final statistics (executions, coverage); exits non-zero on any crash, whose
# input libFuzzer writes into WORK_DIR as crash-<hash> (add it to the regressions folder).
set -euo pipefail
seconds=${1:?usage: run_mavlink_fuzz.sh SECONDS WORK_DIR}
work=${2:?usage: run_mavlink_fuzz.sh SECONDS WORK_DIR}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
clang=${PERCH_CLANGXX:-$(command -v clang++-14 || command -v clang++ || true)}
if [[ -z "$clang" ]]; then
  echo "run_mavlink_fuzz: no clang++ (packaging/install-deps.sh installs clang-14 and libclang-rt-14-dev)" >&2
  exit 1
fi
mkdir -p "$work/corpus" "$work/seeds"
binary="$work/mavlink_parser_fuzz"
sources=("$root/tests/fuzz/mavlink_parser_fuzz.cc" "$root/engine/vehicle/mavlink_frame.cc" "$root/engine/vehicle/mavlink_messages.cc")
if [[ ! -x "$binary" ]] || [[ -n "$(find "${sources[@]}" "$root/engine/vehicle/mavlink_frame.h" "$root/engine/vehicle/mavlink_messages.h" -newer "$binary")" ]]; then
  "$clang" -std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined \
    -fno-sanitize-recover=undefined -I"$root" "${sources[@]}" -o "$binary"
fi
# Seeds: a valid frame of each message Perch knows (written by node-mavlink, an independent
# implementation: a CRC is too hard for the fuzzer to find by chance), each behind a piece-length
# byte as the target reads its input.
seed() { printf '%b' "$(printf '\\x%s' $(echo "$2" | sed 's/../& /g'))" > "$work/seeds/$1"; }

seed heartbeat 15fd09000007010100000000000100020c510303e2cb
seed item ff"fd2500002affbe490000000000000000003f000000000000ad42aa52401c8cfc17050000d0400300100001010600017993"
seed count 10fd04000000ffbe2c00000a000101631d
seed setpoint ff"fd350000c8ffbe540000dc0500000000a03f000020c00000c0c00000003f000000000000803e0000000000000000000000000000c03f00000000c00901010183cd"
seed request ff"fd0400000101013300000200ffbe1206"
seed request_deprecated ff"fd0400000201012800000100ffbe691b"
seed ack ff"fd0300000301012f0000ffbe041ccd"
seed clear ff"fd0200000401012d00000101e824"
seed command ff"fd2000000501014c00000000803f0000c0400000000000000000000000000000000000000000b0000101b874"
seed command_ack ff"fd0a00000601014d0000b000000000000000ffbee5fd"
regressions="$root/tests/fuzz/regressions/mavlink"
mapfile -t kept < <(find "$regressions" -type f ! -name README.md | sort)
if [[ ${#kept[@]} -gt 0 ]]; then
  "$binary" -runs=0 "${kept[@]}"
fi
echo "run_mavlink_fuzz: ${#kept[@]} regression inputs pass"
cd "$work"
"$binary" -max_total_time="$seconds" -print_final_stats=1 -max_len=4096 -timeout=10 "$work/corpus" "$work/seeds"
