#!/usr/bin/env bash
# Installs, from Debian 12's own archive, every package Perch needs to build, test and run, and only
# those that are missing. Idempotent: a second run with nothing missing touches nothing and takes
# well under a second. Needs root (or sudo) only when something is missing.
#
#   bash packaging/install-deps.sh          # build + test dependencies
#   bash packaging/install-deps.sh --list   # print the package list and exit
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # GUI: Qt 6 widgets and OpenGL widgets (QOpenGLWidget hosts the VTK view)
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev libgl-dev
  libqt6svg6  # SVG icon plugin (the app icon is an SVG)
  qt6-svg-dev  # QSvgGenerator: the planning chart saved as SVG
  # the design card's algorithm stack
  libvtk9-dev libopencv-dev libopencv-contrib-dev libeigen3-dev libpcl-dev
  libnlopt-cxx-dev liboctomap-dev
  # formats, CLI, geodesy and photo metadata (session importers)
  nlohmann-json3-dev libcli11-dev libgeographiclib-dev libexiv2-dev libyaml-cpp-dev
  zlib1g-dev libpng-dev libjpeg62-turbo-dev  # the field as compressed VTK XML, PNG and JPEG images
  libdeflate-dev  # inflating the frames' grey PNGs
  # tests and benchmarks; clang's libFuzzer and sanitizer runtimes for the fuzz targets
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev
  # headless GUI tests: a virtual X server with Mesa's software OpenGL
  xvfb xauth libgl1-mesa-dri libglx-mesa0 mesa-utils
  # packaging
  dpkg-dev file
)

# Node.js and npm for the tests' peers (tests/peers, packaging/install-test-peers.sh). A Node.js
# that came from elsewhere may bundle its own npm, which Debian's npm package conflicts with: each
# is installed only when its command is missing.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

if [[ "${1:-}" == "--list" ]]; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
# No recommends: libpcl-dev and libvtk9-dev recommend hundreds of MB of documentation and MPI tools.
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
