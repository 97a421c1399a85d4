#!/usr/bin/env bash
# `make test`: every stage in turn, stopping at the first that fails, then each stage's time.
#   scripts/test.sh lint test-native ...   (the stages are Makefile targets)
set -uo pipefail
cd "$(dirname "$0")/.."
times=()
start=$SECONDS
summary() {
  echo
  echo "stage times:"
  for t in "${times[@]}"; do echo "  $t"; done
  echo "  total $((SECONDS - start)) s"
}
for stage in "$@"; do
  t0=$SECONDS
  echo "== make $stage"
  if ! make --no-print-directory "$stage"; then
    times+=("$stage $((SECONDS - t0)) s (FAILED)")
    summary
    exit 1
  fi
  times+=("$stage $((SECONDS - t0)) s")
done
summary
