#!/usr/bin/env bash
# Builds the PNG decoder's libFuzzer target (tests/fuzz/png_decode_fuzz.cc) and runs it: every
# input in tests/fuzz/regressions/png, then new inputs for SECONDS seconds from seeds of each
# path: 8-bit grey with every filter type over seven IDAT chunks (the decoder's own path), grey
# with a tRNS chunk and 8-bit RGB (libpng's).
#
#   bash tests/fuzz/run_png_fuzz.sh SECONDS WORK_DIR
#
# Exits non-zero on any crash, whose input libFuzzer writes into WORK_DIR as crash-<hash> (add
# it to the regressions folder once fixed).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
source "$root/tests/fuzz/fuzz_lib.sh"
fuzz_begin run_png_fuzz "$@"
binary="$work/png_decode_fuzz"
fuzz_build run_png_fuzz "$binary" "$root/tests/fuzz/png_decode_fuzz.cc" "$root/engine/session/image_codecs.cc" \
  "$root/engine/core/status.cc" -- -I/usr/include/opencv4 -I/usr/include/eigen3 -lopencv_core -lpng -ljpeg -lz -ldeflate
seed "$work" grey_filters 89504e470d0a1a0a0000000d49484452000000090000000a0800000000436e2b62000000104944415478da0164009bff0082b70eee7f1a5039d71037660000001049444154be01f07ec2347f066ed08f025dc751248e77c1f4000000104944415447e340430003026b6e545594a065680405ad0adc00000010494441545d64c4980bb8d4544a048721a99a01adb96b1ea90000001049444154219eb5049cf6a15ef6f15a1d83000bb74b9333280000001049444154ce09d6bbc004e701175c643c7decb0b513c67a270000000f494441548002ec37bc9712dd2e6aae27b42b5e50b6e1b20000000049454e44ae426082
seed "$work" grey_trns 89504e470d0a1a0a0000000d4948445200000004000000030800000000919ff11a0000000274524e530007e8f7589b000000104944415478da63d9e9bdae97457ffea2392c511a3b4e87ab00000007494441543ef3002e7605c4d3e3509f0000000049454e44ae426082
seed "$work" rgb 89504e470d0a1a0a0000000d4948445200000003000000030802000000d94a22e8000000104944415478da63fc1e24a1795ea0724303cbcbeb761cac1400000010494441545e32027f566739313a5f360bbbb7cf4737ff55330000000749444154ee3a00c26f0d21d920e6260000000049454e44ae426082
fuzz_run run_png_fuzz "$binary" "$root/tests/fuzz/regressions/png" "$work" "$seconds" 4096
