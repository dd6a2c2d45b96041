#!/usr/bin/env bash
# Installs the build into a scratch prefix and checks the layout, then builds the .deb with CPack
# and checks it holds the same files. Usage: install_test.sh BUILD_DIR GUI(ON|OFF)
set -euo pipefail
build=$1
gui=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$scratch/prefix" >/dev/null
expected=(bin/perch share/perch/default_options.json share/icons/hicolor/scalable/apps/perch.svg
          share/perch/scenarios/box.json share/perch/scenarios/building.json
          share/perch/scenarios/rooftop.json)
if [[ $gui == ON ]]; then expected+=(bin/perch-gui share/applications/perch.desktop); fi
for f in "${expected[@]}"; do
  [[ -e "$scratch/prefix/$f" ]] || fail "cmake --install did not install $f"
done
"$scratch/prefix/bin/perch" --version | grep -q '^perch ' || fail "the installed perch does not run"
"$scratch/prefix/bin/perch" config --check "$scratch/prefix/share/perch/default_options.json" \
  >/dev/null || fail "the installed default options do not pass the check"
echo "install: ${#expected[@]} files in place"

(cd "$scratch" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch/deb" >/dev/null)
deb=$(ls "$scratch"/deb/*.deb 2>/dev/null | head -n 1)
[[ -n "$deb" ]] || fail "cpack produced no .deb"
listing=$(dpkg-deb -c "$deb")
for f in "${expected[@]}"; do
  grep -q "./usr/$f\$" <<<"$listing" || fail "$(basename "$deb") lacks /usr/$f"
done
depends=$(dpkg-deb -f "$deb" Depends)
grep -q 'libc6' <<<"$depends" || fail "the package's Depends were not computed: $depends"
echo "deb: $(basename "$deb") holds them; Depends: $depends"
