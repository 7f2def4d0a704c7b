"""Many independent `halffield train` runs (algorithms x seeds) as Ray tasks, one summary table.

    cargo build --release                      # the `halffield` binary (on every machine)
    pip install "ray[default]"
    python examples/python/ray_sweep.py --algos ppo,ha-ppo --seeds 0,1,2 --steps 200000 --out sweep
    python examples/python/ray_sweep.py --dry-run                         # print the plan only

Each run is one Ray task (``num_cpus=1``) that runs ``halffield train --algo A --task T --seed S
--steps N --out OUT/A-seedS`` and returns that run's ``eval.json`` (the final evaluation: success
rate, Wilson 95 % interval, steps to goal). The tables of the learning issues are such grids.
With ``RAY_ADDRESS`` set the tasks go to that cluster (``ray start --head`` /
``ray start --address=...``; every machine needs the binary at ``--halffield`` and the output
directory on a shared filesystem, or the summary only has what the tasks returned); otherwise a
local cluster with one task per core. The summary goes to ``OUT/summary.md`` and
``OUT/summary.json``.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time


def run_one(halffield, algo, task, seed, steps, out, extra):
    """One training run; returns its eval.json (or the error)."""
    cmd = [halffield, "train", "--algo", algo, "--task", task, "--seed", str(seed), "--out", out]
    if steps:
        cmd += ["--steps", str(steps)]
    cmd += extra
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    row = {"algo": algo, "task": task, "seed": seed, "out": out, "seconds": round(time.time() - t0, 1)}
    if p.returncode != 0:
        row["error"] = (p.stderr or p.stdout).strip().splitlines()[-1:] or ["exit %d" % p.returncode]
        return row
    try:
        with open(os.path.join(out, "eval.json"), encoding="utf-8") as f:
            row["eval"] = json.load(f)
    except OSError as e:
        row["error"] = [f"no eval.json: {e}"]
    return row


def table(rows):
    lines = [
        "| algo | task | seed | success | Wilson 95 % | steps to goal | train s |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r["algo"], r["task"], r["seed"])):
        e = r.get("eval")
        if e is None:
            lines.append(f"| {r['algo']} | {r['task']} | {r['seed']} | error: {r.get('error')} | | | {r['seconds']} |")
            continue
        w = e.get("wilson95", [None, None])
        lines.append(
            f"| {r['algo']} | {r['task']} | {r['seed']} | {e.get('success_rate', 0):.3f} | "
            f"[{w[0]:.3f}, {w[1]:.3f}] | {e.get('avg_steps_to_goal', float('nan')):.1f} | {r['seconds']} |"
        )
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--algos", default="ppo,h-ppo,pappo,ha-ppo")
    ap.add_argument("--tasks", default="empty-goal")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--steps", type=int, default=None, help="env steps per run (default: the preset's)")
    ap.add_argument("--out", default="sweep")
    ap.add_argument("--halffield", default=shutil.which("halffield") or "target/release/halffield")
    ap.add_argument("--dry-run", action="store_true", help="print the runs, start nothing")
    ap.add_argument("extra", nargs="*", help="more `halffield train` arguments (after --)")
    a = ap.parse_args()
    plan = [
        (algo, task, int(seed), os.path.abspath(os.path.join(a.out, f"{algo}-{task}-seed{seed}")))
        for algo in a.algos.split(",")
        for task in a.tasks.split(",")
        for seed in a.seeds.split(",")
    ]
    if a.dry_run:
        for algo, task, seed, out in plan:
            cmd = [a.halffield, "train", "--algo", algo, "--task", task, "--seed", str(seed), "--out", out]
            cmd += (["--steps", str(a.steps)] if a.steps else []) + a.extra
            print(" ".join(cmd))
        print(f"{len(plan)} runs")
        return
    if not os.path.exists(a.halffield):
        sys.exit(f"no halffield binary at {a.halffield}: cargo build --release, or pass --halffield PATH")
    import ray

    ray.init(address=os.environ.get("RAY_ADDRESS"), ignore_reinit_error=True)
    remote = ray.remote(num_cpus=1)(run_one)
    os.makedirs(a.out, exist_ok=True)
    futures = [remote.remote(os.path.abspath(a.halffield), algo, task, seed, a.steps, out, a.extra)
               for algo, task, seed, out in plan]
    rows = []
    while futures:
        done, futures = ray.wait(futures, num_returns=1)
        r = ray.get(done[0])
        rows.append(r)
        print(json.dumps({k: v for k, v in r.items() if k != "eval"} | {
            "success_rate": r.get("eval", {}).get("success_rate")}), flush=True)
    md = table(rows)
    with open(os.path.join(a.out, "summary.md"), "w", encoding="utf-8") as f:
        f.write(md + "\n")
    with open(os.path.join(a.out, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=1)
    print(md)
    ray.shutdown()


if __name__ == "__main__":
    main()
