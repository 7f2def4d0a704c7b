#!/usr/bin/env bash
# Table 4.1 on `penalty-apart` (scripts/thesis/penalty_apart.toml: the attacker placed apart from the
# ball as the thesis §4.3 starts its episodes), mid-high + bgopp; ALGOS, SEEDS, STEPS as table41.sh
# (which runs it: runs `apart-*` in OUT, one seed by default, no summary).
set -euo pipefail
here=$(dirname "$0")
SEEDS=${SEEDS:-"0"} TASK="$here/penalty_apart.toml" NAME=apart SUMMARY=0 exec "$here/table41.sh" "$@"
