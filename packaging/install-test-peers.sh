#!/usr/bin/env bash
# Installs the npm packages the tests' peers use, pinned by their lockfiles, into the build tree:
# node-mavlink for the MAVLink vehicle of tests/peers/mavlink-vehicle (Node.js and npm come from
# packaging/install-deps.sh). Idempotent: nothing is fetched when the installed lockfile matches.
#
#   bash packaging/install-test-peers.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${1:?usage: install-test-peers.sh BUILD_DIR}
for peer in tests/peers/*/; do
  name=$(basename "$peer")
  target="$build/peers/$name"
  if [[ -f "$target/node_modules/.package-lock.json" ]] && cmp -s "$peer/package-lock.json" "$target/package-lock.json"; then
    continue
  fi
  mkdir -p "$target"
  cp "$peer/package.json" "$peer/package-lock.json" "$target/"
  echo "install-test-peers: npm ci for $name"
  (cd "$target" && npm ci --no-audit --no-fund --loglevel=error)
done
