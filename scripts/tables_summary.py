#!/usr/bin/env python3
"""Prints the README's learning tables from the run directories of scripts/tables.sh.

For every group (task, algorithm) of runs: evaluation success and steps to goal (mean ± std over
the agents, std with ddof 0 as numpy's default; 1,000 episodes each, eval1000.json), the steps and
wall seconds at which the 100-episode training window first reached 0.99 (metrics.csv; runs that
never did are counted), the wall time of the whole run and its end-to-end env steps/s.
"""
import csv
import json
import math
import os
import sys


def mean_std(xs):
    if not xs:
        return float("nan"), float("nan")
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))


def fmt(xs, digits):
    if not xs:
        return "—"
    m, s = mean_std(xs)
    return f"{m:.{digits}f} ± {s:.{digits}f}"


def main(root):
    for task in ("1v0", "1v1"):
        d = os.path.join(root, task)
        if not os.path.isdir(d):
            continue
        groups = {}
        for run in sorted(os.listdir(d)):
            path = os.path.join(d, run)
            if not os.path.isdir(path) or "-seed" not in run:
                continue
            algo = run.rsplit("-seed", 1)[0]
            groups.setdefault(algo, []).append(path)
        print(f"\n{task}: agents | success | steps to goal | reached 0.99 | steps to 0.99 | wall to 0.99, s | run wall, s | steps/s")
        for algo, runs in groups.items():
            succ, stg, s99, t99, wall, sps = [], [], [], [], [], []
            reached = 0
            for r in runs:
                ev = os.path.join(r, "eval1000.json")
                if os.path.exists(ev):
                    e = json.load(open(ev))
                    succ.append(e["success_rate"])
                    if e["goals"] > 0:
                        stg.append(e["avg_steps_to_goal"])
                rows = list(csv.DictReader(open(os.path.join(r, "metrics.csv"))))
                if rows:
                    wall.append(float(rows[-1]["secs"]))
                    sps.append(float(rows[-1]["steps_per_sec"]))
                for row in rows:
                    if int(row["episodes"]) >= 50 and float(row["success_rate"]) >= 0.99:
                        reached += 1
                        s99.append(int(row["steps"]))
                        t99.append(float(row["secs"]))
                        break
            print(
                f"{algo} | {len(runs)} | {fmt(succ, 4)} | {fmt(stg, 1)} | {reached}/{len(runs)} | "
                f"{fmt([s / 1e3 for s in s99], 0)}{'k' if s99 else ''} | {fmt(t99, 0)} | {fmt(wall, 0)} | {fmt(sps, 0)}"
            )
            per = ", ".join(
                f"{os.path.basename(r)}: {json.load(open(os.path.join(r, 'eval1000.json')))['success_rate']:.3f}"
                for r in runs
                if os.path.exists(os.path.join(r, "eval1000.json"))
            )
            print(f"    per agent: {per}")
            train = [
                json.load(open(os.path.join(r, "eval1000-train.json")))["success_rate"]
                for r in runs
                if os.path.exists(os.path.join(r, "eval1000-train.json"))
            ]
            if train:
                print(f"    on the training task: {fmt(train, 3)} ({', '.join(f'{x:.3f}' for x in train)})")
            best = []
            for r in runs:
                rows = list(csv.DictReader(open(os.path.join(r, "metrics.csv"))))
                best.append(max((float(x["success_rate"]) for x in rows), default=0.0))
            print(f"    best training window: {', '.join(f'{b:.2f}' for b in best)}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/tables")
