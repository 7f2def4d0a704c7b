#!/usr/bin/env bash
# The thesis' (seed 004) Table 4.1 on `penalty` with mid + high actions (ψ = mid-high) and the
# S^bgopp observations: SAC, TD3 and DDPG (Table 3.1 learning rates, networks 256:256, γ 0.99),
# SEEDS seeds of each of ALGOS, STEPS env steps (one update per step after a 2,000-step warm-up), then 1,000
# greedy test episodes with agent and ball heatmaps (in each run directory), and the hand-coded row.
# Usage: scripts/thesis/table41.sh [OUT=runs/thesis] ; env ALGOS="sac td3 ddpg" SEEDS="0 1 2"
# STEPS=10000. Runs already evaluated are skipped; the summary covers every run in OUT.
# TASK (default penalty), NAME (the runs' prefix, default table41) and SUMMARY (1: print the
# summary) are for table41_apart.sh.
set -euo pipefail
OUT=${1:-runs/thesis}
SEEDS=${SEEDS:-"0 1 2"}
ALGOS=${ALGOS:-"sac td3 ddpg"}
STEPS=${STEPS:-10000}
BIN=${BIN:-target/release/halffield}
TASK=${TASK:-penalty}
NAME=${NAME:-table41}
mkdir -p "$OUT"
for algo in $ALGOS; do
  for s in $SEEDS; do
    d="$OUT/$NAME-$algo-seed$s"
    [ -f "$d/eval.json" ] && continue
    "$BIN" train --algo "$algo" --task "$TASK" --obs bgopp --action-space mid-high \
      --steps "$STEPS" --seed "$s" --out "$d" > "$d.log" 2>&1 || { echo "$algo seed $s failed (see $d.log)"; continue; }
    grep -E "success rate|done:" "$d.log" | sed "s/^/$algo seed $s: /"
  done
done
"$BIN" eval --task "$TASK" --policy handcoded --episodes 1000 --json > "$OUT/$NAME-handcoded.json"
"$BIN" heatmap --task "$TASK" --policy handcoded --episodes 1000 --entity agent --out "$OUT/$NAME-handcoded-agent.png"
"$BIN" heatmap --task "$TASK" --policy handcoded --episodes 1000 --entity ball --out "$OUT/$NAME-handcoded-ball.png"
[ "${SUMMARY:-1}" = 1 ] || exit 0
python3 - "$OUT" "$NAME" <<'PY'
import json, sys, glob, statistics as st
out, name = sys.argv[1], sys.argv[2]
for algo in ["sac", "td3", "ddpg"]:
    rs = [json.load(open(f)) for f in sorted(glob.glob(f"{out}/{name}-{algo}-seed*/eval.json"))]
    if not rs: continue
    g = [r["success_rate"] for r in rs]; c = [r["avg_steps_to_goal"] for r in rs]
    print(f"{algo}: goal {st.mean(g):.3f} (seeds {', '.join(f'{x:.3f}' for x in g)}), steps to goal {st.mean(c):.1f}, {len(rs)} seeds")
h = json.load(open(f"{out}/{name}-handcoded.json"))
print(f"handcoded: goal {h['success_rate']:.3f}, steps to goal {h['avg_steps_to_goal']:.1f}")
PY
