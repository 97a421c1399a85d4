#!/usr/bin/env bash
# Deployment study (README, "What this shows"): Triple-GAIL on the quick preset, seeds 1-5 (the
# experiment's own runs, retrained bit for bit), evaluated with the selector's argmax label and
# with the marginal policy's mean (eval --mixture), on the validation and the test split.
# Usage: scripts/deployment-study.sh [OUT]   (about 10 minutes on two cores)
set -euo pipefail
out=${1:-results/deployment-study}
cargo build --release --quiet
bin=target/release/triple-gail
mkdir -p "$out"
run() {
  local s=$1
  "$bin" train --algo triple-gail --preset quick --seed "$s" --quiet --out "$out/tg-s$s" > "$out/train-$s.log" 2>&1
  for split in validation test; do
    "$bin" eval --model "$out/tg-s$s/model.bin" --split "$split" --json > "$out/argmax-$split-$s.json"
    "$bin" eval --model "$out/tg-s$s/model.bin" --split "$split" --mixture --json > "$out/mixture-$split-$s.json"
  done
}
run 1 & run 2 & wait
run 3 & run 4 & wait
run 5
python3 - "$out" <<'PY'
import json, statistics as st, sys
out = sys.argv[1]
for split in ["validation", "test"]:
    for mode in ["argmax", "mixture"]:
        rs = [json.load(open(f"{out}/{mode}-{split}-{s}.json")) for s in range(1, 6)]
        sk = [100 * r["skillSuccessRate"] for r in rs]
        su = [100 * r["successRate"] for r in rs]
        print(f"{split:10} {mode:7} skill success {st.mean(sk):.1f} ± {st.stdev(sk):.1f}, success {st.mean(su):.1f} ± {st.stdev(su):.1f}")
PY
