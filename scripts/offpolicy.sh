#!/usr/bin/env bash
# The off-policy learners' result rows of the README ("Off-policy learners"): each run trains with
# the learner's default config (`Config::off_policy`: 300k env steps, replay 1e5, 10k random
# warm-up steps, ε 1.0 → 0.01 over 100k steps, one update per 4 env steps), then is evaluated
# greedily for 1,000 episodes (evaluation seed 7). One training at a time, niced; finished runs
# are skipped.
#
#   scripts/offpolicy.sh dqn      # dqn, double-dqn, dueling-dqn, d3qn × SEEDS on empty-goal and
#                                 # against-keeper-easy, HFO's high-level actions
#   scripts/offpolicy.sh pdqn     # p-dqn, mp-dqn × SEEDS on empty-goal, and trained on
#                                 # against-keeper-easy, evaluated on against-keeper
#   scripts/offpolicy.sh summary  # greedy success / steps to goal per row (mean ± std over seeds)
#
# Knobs (environment): BIN, OUT, SEEDS, DQNS, PDQNS, STEPS.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-target/release/halffield}
OUT=${OUT:-runs/offpolicy}
SEEDS=${SEEDS:-"0 1 2 3 4"}
DQNS=${DQNS:-"d3qn dqn double-dqn dueling-dqn"}
PDQNS=${PDQNS:-"mp-dqn p-dqn"}
STEPS=${STEPS:-300000}
what=${1:-summary}
mkdir -p "$OUT"

run() { # run ALGO TRAIN_TASK EVAL_TASK SEED
    local d="$OUT/$1-$2-seed$4"
    if [ ! -f "$d/latest.json" ] || [ -e "$d/train.lock" ]; then
        nice -n 10 "$BIN" train --algo "$1" --task "$2" --steps "$STEPS" --seed "$4" --out "$d"
    fi
    if [ ! -f "$d/eval-$3-greedy.json" ]; then
        nice -n 10 "$BIN" eval --checkpoint "$d/latest.json" --task "$3" --episodes 1000 --seed 7 \
            --greedy --json > "$d/eval-$3-greedy.json"
    fi
}

case "$what" in
dqn)
    for a in $DQNS; do for t in empty-goal against-keeper-easy; do for s in $SEEDS; do
        run "$a" "$t" "$t" "$s"
    done; done; done ;;
pdqn)
    for a in $PDQNS; do for s in $SEEDS; do
        run "$a" empty-goal empty-goal "$s"
        run "$a" against-keeper-easy against-keeper "$s"
    done; done ;;
summary)
    python3 - "$OUT" <<'PY'
import json, glob, os, statistics as st, sys
out = sys.argv[1]
rows = {}
for f in sorted(glob.glob(os.path.join(out, "*", "eval-*-greedy.json"))):
    run = os.path.basename(os.path.dirname(f))
    key = (run.rsplit("-seed", 1)[0], os.path.basename(f)[5:-12])
    r = json.load(open(f))
    rows.setdefault(key, []).append((r["success_rate"], r["avg_steps_to_goal"]))
for (run, task), v in sorted(rows.items()):
    s = [x[0] for x in v]; g = [x[1] for x in v]
    sd = st.stdev(s) if len(s) > 1 else 0.0
    print(f"{run} → {task}: greedy success {st.mean(s):.4f} ± {sd:.4f} ({', '.join(f'{x:.3f}' for x in s)}), "
          f"{st.mean(g):.1f} steps to goal, {len(s)} agent(s)")
PY
    ;;
*) echo "usage: $0 dqn|pdqn|summary" >&2; exit 2 ;;
esac
