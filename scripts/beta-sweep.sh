#!/usr/bin/env bash
# The beta sweep of i80-intent (README, "i80-intent: the experiment"): GAIL, CGAIL and
# Triple-GAIL on the quick preset with seeds 1-5 on the benchmark at beta 0 and 3 (kappa 0.5);
# beta 1 is the headline grid (docs/results/intent). Each beta is an `experiment` of its own, so
# its runs carry the benchmark's deployments and measures. Then `triple-gail sweep` writes
# beta-sweep.md and beta-sweep.svg: modeTv, controllability, the abort rate and skill success
# against beta, i80-synthetic as the large-beta end.
# Usage: scripts/beta-sweep.sh [OUT]   (about 15 minutes a beta here, both cores)
set -euo pipefail
out=${1:-docs/results/beta-sweep}
cargo build --release --quiet
bin=target/release/triple-gail
mkdir -p "$out"
for beta in 0 3; do
  "$bin" demos --benchmark i80-intent --beta "$beta" --out "target/beta-sweep/demos-beta$beta" --bytes --json > /dev/null
  "$bin" experiment --demos "target/beta-sweep/demos-beta$beta" --variants gail,cgail,triple-gail --seeds 5 \
    --jobs 2 --quiet --out "$out/beta$beta" > /dev/null
done
# the synthetic benchmark as the large-beta end: the headline grid's first seeds
# (each folder records its benchmark, so the sweep reads each point's beta from it)
"$bin" sweep "$out/beta0" docs/results/intent "$out/beta3" docs/results \
  --seeds 5 --out "$out"
