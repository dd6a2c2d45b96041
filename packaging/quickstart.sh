#!/usr/bin/env bash
# The README's two Quick start commands, from the repository root:
#   bash packaging/quickstart.sh run    # set up, build, run the main job
#   bash packaging/quickstart.sh test   # set up, build, run the whole test suite
# Both install only missing packages, configure once, and rebuild incrementally.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

mode=${1:-}
case "$mode" in
  run|test) ;;
  *) echo "usage: bash packaging/quickstart.sh run|test" >&2; exit 2 ;;
esac

build=${PERCH_BUILD_DIR:-build}
jobs=${PERCH_JOBS:-2}

bash packaging/install-deps.sh
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j "$jobs"

if [[ $mode == test ]]; then
  bash packaging/install-test-peers.sh "$build"
  # GUI tests start their own virtual X server (xvfb-run), so no display is needed here.
  exec ctest --test-dir "$build" --output-on-failure -j "$jobs"
fi

# The main job on the bundled default session: the building overflight at 6.51 m (see
# sessions/README.md), simulated once; bit-identical for its seed, so it is not stored. A session
# an older build simulated (without the landing target Table II's measure judges on, the
# geodetic origin the export needs, or older still without the vehicle block) is made again.
session="$build/sessions/building-6.51"
if ! grep -qs '"geodetic_origin"' "$session/session.json" || ! grep -qs '"evaluation"' "$session/ground_truth/scene.json"; then
  mkdir -p "$build/sessions"
  "$build/bin/perch" simulate building --altitude 6.51 --seed 1 --out "$session" --force
fi
# The GUI replaying the session when there is a display; otherwise the headless replay.
if [[ -n "${DISPLAY:-}" ]]; then
  exec "$build/bin/perch-gui" "$session" --replay
fi
mkdir -p "$build/replay"  # perch replay refuses an --out whose parent folder is missing
"$build/bin/perch" replay "$session" --out "$build/replay/building-6.51"
