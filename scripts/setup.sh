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

# npm test tools (Khronos glTF-Validator, three, playwright-core), pinned by package-lock.json,
# installed into the repo when a package is missing or not at its locked version. (gltf-validator
# has no .bin entry, so the old test of node_modules/.bin/gltf-validator reinstalled every time.)
# A node_modules symlink (a git worktree sharing another checkout's) is never reinstalled: npm ci
# would empty the directory it points to.
installed() {
  node -e 'const l = require("./package-lock.json");
    for (const [p, v] of Object.entries(l.packages || {})) {
      if (!p) continue;
      let i;
      try { i = require("./" + p + "/package.json"); } catch (e) { process.exit(1); }
      if (i.version !== v.version) process.exit(1);
    }' 2>/dev/null
}
if [ -L node_modules ]; then
  installed || echo "setup: node_modules is a symlink and not at package-lock.json's versions (not reinstalled)" >&2
elif ! installed; then
  echo "setup: installing npm test tools" >&2
  npm ci --no-audit --no-fund --loglevel=error >/dev/null
fi
