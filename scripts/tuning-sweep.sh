#!/usr/bin/env bash
# Tuning sweep on the validation split (README, "What this shows"): Triple-GAIL on the quick
# preset, seeds 1-3, with omega, lambda_G's ceiling or lambda_E changed one at a time from the
# preset. Only validation is read. Usage: scripts/tuning-sweep.sh [OUT]   (about 15 minutes)
set -euo pipefail
out=${1:-results/tuning-sweep}
cargo build --release --quiet
bin=target/release/triple-gail
mkdir -p "$out"
declare -A overrides=(
  [omega-0.3]='{"omega":0.3}'
  [omega-0.7]='{"omega":0.7}'
  [lambdaG-0.1]='{"lambdaG":{"max":0.1,"warmup":5,"ramp":10}}'
  [lambdaG-1.0]='{"lambdaG":{"max":1.0,"warmup":5,"ramp":10}}'
  [lambdaE-0.3]='{"lambdaE":0.3}'
)
one() {
  local name=$1 s=$2
  echo "${overrides[$name]}" > "$out/$name.json"
  "$bin" train --algo triple-gail --preset quick --seed "$s" --config "$out/$name.json" --quiet \
    --out "$out/$name-s$s" > "$out/$name-s$s.log" 2>&1
  "$bin" eval --model "$out/$name-s$s/model.bin" --split validation --json > "$out/$name-val-$s.json"
}
for name in "${!overrides[@]}"; do
  one "$name" 1 & one "$name" 2 & wait
  one "$name" 3
done
python3 - "$out" "${!overrides[@]}" <<'PY'
import json, statistics as st, sys
out, names = sys.argv[1], sorted(sys.argv[2:])
for n in names:
    sk = [100 * json.load(open(f"{out}/{n}-val-{s}.json"))["skillSuccessRate"] for s in (1, 2, 3)]
    print(f"{n:12} validation skill success {st.mean(sk):.1f} ± {st.stdev(sk):.1f}  {[round(x, 1) for x in sk]}")
PY
