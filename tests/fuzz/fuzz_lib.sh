# Shared steps of the libFuzzer scripts (run_mavlink_fuzz.sh, run_png_fuzz.sh), sourced by them.
# The project builds with g++; libFuzzer needs clang (clang-14 and libclang-rt-14-dev from
# packaging/install-deps.sh). Each target is built with AddressSanitizer and
# UndefinedBehaviorSanitizer, replays its regression inputs, then fuzzes.

# fuzz_begin NAME SECONDS WORK_DIR: the script's two arguments checked, into $seconds and $work,
# and WORK_DIR's corpus and seeds folders made.
fuzz_begin() {
  local name=$1
  seconds=${2:?usage: $name.sh SECONDS WORK_DIR}
  work=${3:?usage: $name.sh SECONDS WORK_DIR}
  mkdir -p "$work/corpus" "$work/seeds"
}

# fuzz_build NAME BINARY SOURCES... [-- EXTRA_FLAGS...]: (re)builds BINARY when a source, or a
# header in a source's folder, is newer.
fuzz_build() {
  local name=$1 binary=$2
  shift 2
  local sources=() flags=()
  while [[ $# -gt 0 && $1 != -- ]]; do sources+=("$1"); shift; done
  [[ $# -gt 0 ]] && shift
  flags=("$@")
  local clang=${PERCH_CLANGXX:-$(command -v clang++-14 || command -v clang++ || true)}
  if [[ -z "$clang" ]]; then
    echo "$name: no clang++ (packaging/install-deps.sh installs clang-14 and libclang-rt-14-dev)" >&2
    exit 1
  fi
  local dirs=()
  for s in "${sources[@]}"; do dirs+=("$(dirname "$s")"); done
  if [[ ! -x "$binary" ]] || [[ -n "$(find "${sources[@]}" "${dirs[@]}" -maxdepth 1 -name '*.h' -newer "$binary")" ]] ||
     [[ -n "$(find "${sources[@]}" -newer "$binary")" ]]; then
    "$clang" -std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined \
      -fno-sanitize-recover=undefined -I"$root" "${sources[@]}" "${flags[@]}" -o "$binary"
  fi
}

# fuzz_run NAME BINARY REGRESSIONS_DIR WORK SECONDS MAX_LEN: every kept input once, then new
# inputs for SECONDS seconds from WORK/corpus and WORK/seeds. libFuzzer prints its statistics
# and exits non-zero on a crash, whose input it writes into WORK as crash-<hash>.
fuzz_run() {
  local name=$1 binary=$2 regressions=$3 work=$4 seconds=$5 max_len=$6
  local kept=()
  mapfile -t kept < <(find "$regressions" -type f ! -name README.md | sort)
  if [[ ${#kept[@]} -gt 0 ]]; then
    "$binary" -runs=0 "${kept[@]}"
  fi
  echo "$name: ${#kept[@]} regression inputs pass"
  cd "$work"
  "$binary" -max_total_time="$seconds" -print_final_stats=1 -max_len="$max_len" -timeout=10 \
    "$work/corpus" "$work/seeds"
}

# seed WORK NAME HEX: a seed input from its bytes in hexadecimal.
seed() { printf '%b' "$(printf '\\x%s' $(echo "$3" | sed 's/../& /g'))" > "$1/seeds/$2"; }
