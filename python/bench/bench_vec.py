"""Throughput of halffield's vector env from Python: env steps per second with random actions.

Usage: python bench/bench_vec.py [--task empty-goal] [--num-envs 64] [--steps 2000000]
       [--action-space parameterized] [--autoreset-mode next-step] [--threads 1] [--copy]

Random actions are drawn with numpy for the whole batch each step (uniform kind, uniform
parameters within HFO's bounds), as a random-policy rollout would; the time includes drawing
them, the Python call, the Rust step and the output buffers. One line of JSON is printed, with
the rate per wall-clock second and per second of the process's CPU time (equal on a quiet
machine; on a shared one the CPU-time rate is the one-core figure).
"""

import argparse
import json
import os
import time

import numpy as np

import halffield


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="empty-goal")
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=2_000_000, help="env steps in all")
    ap.add_argument("--action-space", default="parameterized")
    ap.add_argument("--autoreset-mode", default="next-step")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--copy", action="store_true", help="return copies (Gymnasium's default)")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    env = halffield.make_vec(
        a.task,
        a.num_envs,
        action_space=a.action_space,
        autoreset_mode=a.autoreset_mode,
        threads=a.threads,
        copy=a.copy,
    )
    rng = np.random.default_rng(a.seed)
    n = a.num_envs
    space = env.single_action_space
    lows = highs = None
    if a.action_space.startswith("parameterized"):
        boxes = space.spaces[1:]
        lows = np.concatenate([b.low for b in boxes]).astype(np.float64)
        span = np.concatenate([b.high - b.low for b in boxes]).astype(np.float64)
        k = space.spaces[0].n
        edges = np.cumsum([0] + [b.shape[0] for b in boxes])
        slices = [slice(edges[i], edges[i + 1]) for i in range(len(boxes))]

        # (Generator.uniform with array bounds costs ~80 µs per batch here: scale random() instead.)
        def draw():
            p = rng.random((n, lows.shape[0]))
            p *= span
            p += lows
            kinds = (rng.random(n) * k).astype(np.int64)
            return (kinds, *(p[:, sl] for sl in slices))
    elif a.action_space in ("flat", "flat-unit"):
        low = space.low.astype(np.float64)
        span = (space.high - space.low).astype(np.float64)

        def draw():
            p = rng.random((n, 6))
            p *= span
            p += low
            return p
    else:
        def draw():
            return (rng.random(n) * space.n).astype(np.int64)

    env.reset(seed=a.seed)
    batches = max(1, a.steps // n)
    ends = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    for _ in range(batches):
        _, _, te, tr, _ = env.step(draw())
        ends += int(te.sum() + tr.sum())
    dt = time.perf_counter() - t0
    cpu = time.process_time() - c0
    print(json.dumps({
        "task": a.task, "num_envs": n, "action_space": a.action_space,
        "autoreset_mode": a.autoreset_mode, "threads": env.threads, "copy": a.copy,
        "env_steps": batches * n, "seconds": round(dt, 3),
        "env_steps_per_s": round(batches * n / dt),
        # Per second of this process's CPU time: the one-core figure when other jobs share the cores.
        "cpu_seconds": round(cpu, 3), "env_steps_per_cpu_s": round(batches * n / cpu),
        "episodes_ended": ends,
        "cpu": os.cpu_count(),
    }))


if __name__ == "__main__":
    main()
