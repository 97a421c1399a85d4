#!/usr/bin/env bash
# The beta sweep of i80-intent (README, "i80-intent: the experiment"): GAIL, CGAIL and
# Triple-GAIL on the quick preset with seeds 1-5 on the benchmark at beta 0 and 3 (kappa 0.5);
# beta 1 is the headline grid (docs/results/intent). Each beta is an `experiment` of its own, so
# its runs carry the benchmark's deployments and measures. Then `beta-sweep.md`: modeTv,
# controllability and the abort rate against beta.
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
python3 - "$out" <<'PY'
import glob, json, os, statistics as st, sys
out = sys.argv[1]
dirs = {0: f"{out}/beta0", 1: "docs/results/intent", 3: f"{out}/beta3"}
def runs(d, v):
    rs = []
    for p in sorted(glob.glob(f"{d}/runs/{v}-s*.json")):
        seed = int(p.rsplit("-s", 1)[1].split(".")[0])
        if seed <= 5:
            rs.append(json.load(open(p)))
    return rs
def cell(xs, digits):
    xs = [x for x in xs if x is not None]
    if not xs:
        return "-"
    m = st.mean(xs)
    if len(xs) < 2:
        return f"{m:.{digits}f}"
    t = {2: 12.706, 3: 4.303, 4: 3.182, 5: 2.776}.get(len(xs), 2.776)
    h = t * st.stdev(xs) / len(xs) ** 0.5
    return f"{m:.{digits}f} [{m - h:.{digits}f}, {m + h:.{digits}f}]"
lines = ["| beta | model | seeds | modeTv, argmax | modeTv, stochastic | controllability min | abort (%) |",
         "|---|---|---|---|---|---|---|"]
for beta, d in dirs.items():
    if not os.path.isdir(d):
        continue
    for v in ["gail", "cgail", "triple-gail"]:
        rs = runs(d, v)
        if not rs:
            continue
        dep = lambda r, k: r.get("deployments", {}).get(k)
        stoch = "sampled" if v == "gail" else "sample-commit"
        tv = [dep(r, "argmax")["modes"]["modeTv"] for r in rs if dep(r, "argmax")]
        tvs = [dep(r, stoch)["modes"]["modeTv"] for r in rs if dep(r, stoch)]
        ctl = [(dep(r, "argmax").get("commanded") or {}).get("controllability", {}).get("min")
               for r in rs if dep(r, "argmax")]
        ab = [100 * dep(r, "argmax")["modes"]["abortRate"] for r in rs if dep(r, "argmax")]
        lines.append(f"| {beta} | {v} | {len(rs)} | {cell(tv, 3)} | {cell(tvs, 3)} | {cell(ctl, 2)} | {cell(ab, 1)} |")
    base = json.load(open(f"{d}/baselines.json")).get("intent", {})
    for name in ["label-blind autopilot", "intent autopilot, sampled label"]:
        r = base.get(name)
        if r:
            lines.append(f"| {beta} | {name} (learns nothing) | - | {r['modes']['modeTv']:.3f} | - | "
                         f"{r['commanded']['controllability']['min']:.2f} | {100 * r['modes']['abortRate']:.1f} |")
open(f"{out}/beta-sweep.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
