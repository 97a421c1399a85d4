#!/usr/bin/env bash
# Idempotent set-up of everything the build and tests need on a fresh machine.
#   scripts/setup.sh wasm     rustup's wasm32 target, wasm-bindgen-cli (the exact version in
#                             Cargo.lock) and wasm-pack
#   scripts/setup.sh browser  Debian's chromium and chromium-driver, and the npm test deps
#   scripts/setup.sh highway-env  a Python venv in target/highway-env with the pinned highway-env
#                             that `make bench` measures as its simulator baseline (from PyPI)
set -euo pipefail
cd "$(dirname "$0")/.."

need_wasm() {
  if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
  fi
  local want
  want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3 }' Cargo.lock)
  [ -n "$want" ] || { echo "setup: wasm-bindgen not found in Cargo.lock" >&2; exit 1; }
  if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$want" ]; then
    echo "setup: installing wasm-bindgen-cli $want (several minutes, once)"
    # --locked can fail when a pinned dependency version is not served by the registry
    cargo install wasm-bindgen-cli --version "$want" --locked || cargo install wasm-bindgen-cli --version "$want" --force
  fi
  if ! command -v wasm-pack >/dev/null; then
    echo "setup: installing wasm-pack (about 5 minutes, once)"
    cargo install wasm-pack --locked || cargo install wasm-pack
  fi
}

need_browser() {
  if [ ! -x /usr/bin/chromium ]; then
    echo "setup: installing Debian's chromium"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q chromium chromium-driver
  fi
  if [ ! -d tests/js/node_modules/playwright-core ] || [ ! -d tests/js/node_modules/typescript ]; then
    (cd tests/js && npm ci --no-audit --no-fund)
  fi
}

need_highway_env() {
  local venv=target/highway-env req=scripts/bench-highway-env/requirements.txt
  if [ ! -f "$venv/.installed" ] || ! cmp -s "$req" "$venv/.installed"; then
    echo "setup: installing highway-env into $venv (from PyPI, once)"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$req"
    cp "$req" "$venv/.installed"
  fi
}

for what in "$@"; do
  case "$what" in
    wasm) need_wasm ;;
    browser) need_browser ;;
    highway-env) need_highway_env ;;
    *) echo "setup: unknown target $what" >&2; exit 2 ;;
  esac
done
