#!/usr/bin/env bash
# Table 4.1 on `penalty-apart` (scripts/thesis/penalty_apart.toml: the attacker placed apart from the
# ball as the thesis §4.3 starts its episodes), mid-high + bgopp; ALGOS, SEEDS, STEPS as table41.sh.
set -euo pipefail
OUT=${1:-runs/thesis}
SEEDS=${SEEDS:-"0"}
ALGOS=${ALGOS:-"sac td3 ddpg"}
STEPS=${STEPS:-10000}
BIN=${BIN:-target/release/halffield}
TASK=$(dirname "$0")/penalty_apart.toml
mkdir -p "$OUT"
for algo in $ALGOS; do
  for s in $SEEDS; do
    d="$OUT/apart-$algo-seed$s"
    [ -f "$d/eval.json" ] && continue
    "$BIN" train --algo "$algo" --task "$TASK" --obs bgopp --action-space mid-high \
      --steps "$STEPS" --seed "$s" --out "$d" > "$d.log" 2>&1 || { echo "$algo seed $s failed (see $d.log)"; continue; }
    grep -E "success rate|done:" "$d.log" | sed "s/^/$algo seed $s: /"
  done
done
"$BIN" eval --task "$TASK" --policy handcoded --episodes 1000 --json > "$OUT/apart-handcoded.json"
"$BIN" heatmap --task "$TASK" --policy handcoded --episodes 1000 --entity agent --out "$OUT/apart-handcoded-agent.png"
"$BIN" heatmap --task "$TASK" --policy handcoded --episodes 1000 --entity ball --out "$OUT/apart-handcoded-ball.png"
