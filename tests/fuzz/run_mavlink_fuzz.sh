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
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
source "$root/tests/fuzz/fuzz_lib.sh"
fuzz_begin run_mavlink_fuzz "$@"
binary="$work/mavlink_parser_fuzz"
fuzz_build run_mavlink_fuzz "$binary" "$root/tests/fuzz/mavlink_parser_fuzz.cc" "$root/engine/vehicle/mavlink_frame.cc" \
  "$root/engine/vehicle/mavlink_messages.cc"
# Seeds: a valid frame of each message Perch knows (written by node-mavlink, an independent
# implementation: a CRC is too hard for the fuzzer to find by chance), each behind a piece-length
# byte as the target reads its input.
seed "$work" heartbeat 15fd09000007010100000000000100020c510303e2cb
seed "$work" item ff"fd2500002affbe490000000000000000003f000000000000ad42aa52401c8cfc17050000d0400300100001010600017993"
seed "$work" count 10fd04000000ffbe2c00000a000101631d
seed "$work" setpoint ff"fd350000c8ffbe540000dc0500000000a03f000020c00000c0c00000003f000000000000803e0000000000000000000000000000c03f00000000c00901010183cd"
seed "$work" request ff"fd0400000101013300000200ffbe1206"
seed "$work" request_deprecated ff"fd0400000201012800000100ffbe691b"
seed "$work" ack ff"fd0300000301012f0000ffbe041ccd"
seed "$work" clear ff"fd0200000401012d00000101e824"
seed "$work" command ff"fd2000000501014c00000000803f0000c0400000000000000000000000000000000000000000b0000101b874"
seed "$work" command_ack ff"fd0a00000601014d0000b000000000000000ffbee5fd"
fuzz_run run_mavlink_fuzz "$binary" "$root/tests/fuzz/regressions/mavlink" "$work" "$seconds" 4096
