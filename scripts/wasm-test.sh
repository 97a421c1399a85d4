#!/usr/bin/env bash
# Run the wasm-bindgen tests under Node and fail unless tests really ran: wasm-pack exits 0 when
# it skipped every test (wrong argument form, or files configured run_in_browser).
set -euo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# only tests/node.rs: the library's unit tests and the other test files are native (plain #[test]),
# and building them for wasm32 would cost minutes for nothing
wasm-pack test --node --release -- --test node -- --nocapture 2>&1 | tee "$log"
passed=$(grep -Eo 'test result: ok\. [0-9]+ passed' "$log" | awk '{s += $4} END {print s + 0}')
if grep -q 'test result: FAILED' "$log"; then
  echo "wasm tests failed" >&2; exit 1
fi
if [ "$passed" -lt "${MIN_WASM_TESTS:-1}" ]; then
  echo "wasm-pack ran $passed tests; expected at least ${MIN_WASM_TESTS:-1}" >&2; exit 1
fi
echo "wasm tests under node: $passed passed"
