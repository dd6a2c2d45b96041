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
  # GUI tests start their own virtual X server (xvfb-run), so no display is needed here.
  exec ctest --test-dir "$build" --output-on-failure -j "$jobs"
fi

# The main job. Until `perch replay` exists (the stereo issue), the GUI shell when there is a
# display, and otherwise the CLI's version banner.
if [[ -n "${DISPLAY:-}" ]]; then
  exec "$build/bin/perch-gui"
fi
"$build/bin/perch" --version
echo "No display: perch-gui needs one (try: xvfb-run -a $build/bin/perch-gui --screenshot window.png)."
