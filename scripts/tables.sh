#!/usr/bin/env bash
# Reproduces the learning tables of the README (section "Learning"): every run trains with the
# default (`fast`) config on a fixed step budget, then is evaluated for 1,000 stochastic episodes
# (evaluation seed 7). One training process at a time, niced; finished runs are skipped, so the
# script can be stopped and started again.
#
#   scripts/tables.sh 1v0        # 4 algorithms × seeds 0–4 on empty-goal
#   scripts/tables.sh 1v1        # HA-PPO × seeds 0–2, 1.5M steps: train on against-keeper-easy,
#                                # evaluate on against-keeper (and on the training task)
#   OUT=runs/tables-3m STEPS_1V1=3000000 scripts/tables.sh 1v1   # the 3M-step row
#   scripts/tables.sh summary    # the tables (mean ± std over seeds) from the run directories
#   scripts/tables.sh            # all three
#
# Knobs (environment): BIN, OUT, STEPS_1V0, STEPS_1V1, ALGOS, SEEDS_1V0, ALGOS_1V1, SEEDS_1V1.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-target/release/halffield}
OUT=${OUT:-runs/tables}
STEPS_1V0=${STEPS_1V0:-1000000}
STEPS_1V1=${STEPS_1V1:-1500000}
ALGOS=${ALGOS:-"ha-ppo h-ppo ppo pappo"}
SEEDS_1V0=${SEEDS_1V0:-"0 1 2 3 4"}
ALGOS_1V1=${ALGOS_1V1:-"ha-ppo"}
SEEDS_1V1=${SEEDS_1V1:-"0 1 2"}
what=${1:-all}

if [ ! -x "$BIN" ]; then
    echo "no binary at $BIN: run cargo build --release first (or set BIN)" >&2
    exit 1
fi
mkdir -p "$OUT"
# The final evaluation is done below with 1,000 episodes, so the trainer's own is switched off.
# `pappo` is PAPPO with its default (factored) clip; `pappo-printed` is eq. 5 as printed
# (`pappo_clip = "printed"`, see src/learn/pappo.rs); `pappo-factored` names the default explicitly.
config_for() { # config_for ALGO → path of its config file
    local f="$OUT/$1.toml"
    printf 'eval_episodes = 0\n' > "$f"
    if [ "$1" = pappo-factored ]; then printf 'pappo_clip = "factored"\n' >> "$f"; fi
    if [ "$1" = pappo-printed ]; then printf 'pappo_clip = "printed"\n' >> "$f"; fi
    echo "$f"
}

algo_of() { # algo_of NAME → the --algo of a row name (pappo-printed, pappo-factored → pappo)
    case "$1" in pappo-*) echo pappo ;; *) echo "$1" ;; esac
}

run() { # run TRAIN_TASK EVAL_TASK ALGO SEED STEPS DIR
    local train_task=$1 eval_task=$2 algo=$3 seed=$4 steps=$5 dir=$6
    if [ ! -f "$dir/done" ]; then
        rm -rf "$dir"; mkdir -p "$(dirname "$dir")"
        echo "$(date +%T) train $algo $train_task seed $seed, $steps steps → $dir"
        nice -n 10 "$BIN" train --algo "$(algo_of "$algo")" --task "$train_task" --steps "$steps" \
            --seed "$seed" --config "$(config_for "$algo")" --out "$dir" > "$dir.log" 2>&1
        touch "$dir/done"
    fi
    if [ ! -f "$dir/eval1000.json" ]; then
        echo "$(date +%T) eval $dir on $eval_task"
        nice -n 10 "$BIN" eval --checkpoint "$dir/latest.json" --task "$eval_task" --episodes 1000 \
            --seed 7 --json > "$dir/eval1000.json.partial"
        mv "$dir/eval1000.json.partial" "$dir/eval1000.json"
    fi
    if [ "$train_task" != "$eval_task" ] && [ ! -f "$dir/eval1000-train.json" ]; then
        nice -n 10 "$BIN" eval --checkpoint "$dir/latest.json" --episodes 1000 --seed 7 --json \
            > "$dir/eval1000-train.json.partial"
        mv "$dir/eval1000-train.json.partial" "$dir/eval1000-train.json"
    fi
}

if [ "$what" = 1v0 ] || [ "$what" = all ]; then
    for algo in $ALGOS; do
        for seed in $SEEDS_1V0; do
            run empty-goal empty-goal "$algo" "$seed" "$STEPS_1V0" "$OUT/1v0/$algo-seed$seed"
        done
    done
fi
if [ "$what" = 1v1 ] || [ "$what" = all ]; then
    for algo in $ALGOS_1V1; do
        for seed in $SEEDS_1V1; do
            run against-keeper-easy against-keeper "$algo" "$seed" "$STEPS_1V1" "$OUT/1v1/$algo-seed$seed"
        done
    done
fi
if [ "$what" = summary ] || [ "$what" = all ]; then
    python3 scripts/tables_summary.py "$OUT"
fi
