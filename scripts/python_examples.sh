#!/usr/bin/env bash
# The Python training examples end to end (not in CI: RLlib brings Ray and PyTorch).
# Usage: scripts/python_examples.sh [VENV]   (default .venv-examples; created if missing)
# Installs the package with SB3 and RLlib, then runs: RLlib PPO for 2 iterations with 1 and with 2
# env runners (one JSON line per iteration and a summary each), a short SB3 PPO run, and the Ray
# sweep's dry run. Prints the figures the README quotes.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${1:-.venv-examples}"
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/pip" install -q ./python "stable-baselines3>=2.3" "ray[rllib]"
for n in 1 2; do
    echo "== RLlib PPO, $n env runner(s), 2 iterations"
    "$VENV/bin/python" examples/python/rllib_ppo.py --num-env-runners "$n" --iterations 2 2>/dev/null | grep '^{'
done
echo "== SB3 PPO, 20k steps (a smoke run; the README's result is 1M+ steps)"
"$VENV/bin/python" examples/python/sb3_ppo.py --timesteps 20000 --eval-episodes 20
echo "== Ray sweep plan"
"$VENV/bin/python" examples/python/ray_sweep.py --dry-run --algos ppo,ha-ppo --seeds 0,1 --steps 200000
