#!/usr/bin/env bash
# PA-DDPG on `empty-goal` (low-level features, HFO's DASH/TURN/KICK with inverting gradients),
# SEEDS seeds of STEPS env steps (one update per step after 5,000 random steps), 1,000 greedy
# test episodes each. Usage: scripts/thesis/pa_ddpg.sh [OUT=runs/thesis]; env SEEDS, STEPS=40000.
set -euo pipefail
OUT=${1:-runs/thesis}
SEEDS=${SEEDS:-"0"}
STEPS=${STEPS:-40000}
BIN=${BIN:-target/release/halffield}
HERE=$(dirname "$0")
mkdir -p "$OUT"
for s in $SEEDS; do
  d="$OUT/pa-ddpg-empty-goal-seed$s"
  "$BIN" train --algo pa-ddpg --task empty-goal --steps "$STEPS" --seed "$s" \
    --config "$HERE/pa_ddpg.toml" --out "$d" > "$d.log" 2>&1 || { echo "seed $s failed (see $d.log)"; continue; }
  grep -E "success rate|done:" "$d.log" | sed "s/^/pa-ddpg seed $s: /"
done
