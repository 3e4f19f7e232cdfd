#!/bin/sh
# Installs everything strata needs to build and test, from Debian packages and npm.
# Safe to run any number of times.
set -eu
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES="build-essential cmake pkg-config libdraco-dev libtinygltf-dev libeigen3-dev \
  libgtest-dev libgmock-dev nlohmann-json3-dev libcli11-dev libbenchmark-dev libmeshoptimizer-dev \
  gltfpack python3 emscripten chromium clang-14 libclang-rt-14-dev llvm-14"
# emscripten builds the WebAssembly decoder (web/build.sh); chromium runs the browser tests (tests/web);
# clang-14 with its runtime (libFuzzer, sanitizers) and llvm-14 build and run the fuzz harnesses
# (scripts/fuzz.sh).

missing=""
for p in $DEBIAN_PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
# node and npm: the machine's own when present (it may carry a newer one than Debian's).
command -v npm >/dev/null 2>&1 || missing="$missing nodejs npm"
if [ -n "$missing" ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing$missing" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

# npm test tools (Khronos glTF-Validator), pinned by package-lock.json, installed into the repo.
if [ ! -x node_modules/.bin/gltf-validator ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "setup: installing npm test tools" >&2
  npm ci --no-audit --no-fund --loglevel=error >/dev/null
fi
