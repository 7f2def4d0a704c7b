"""RLlib PPO (new API stack) on halffield, with N env-runner processes on a Ray cluster.

    pip install ./python "ray[rllib]" torch
    python examples/python/rllib_ppo.py --num-env-runners 2 --iterations 5

Cluster: with ``RAY_ADDRESS`` set (``ray start --head`` on one machine prints it; the other
machines join with ``ray start --address=HEAD:6379``, each with halffield installed) the script
connects to that cluster and Ray places the env runners on any of its machines; without it,
``ray.init()`` starts a local one-machine cluster. Each iteration prints one JSON line (env steps
sampled, env steps/s, mean episode return); the last line sums the run up.
"""

import argparse
import json
import os
import time


def env_creator(cfg):
    import halffield

    return halffield.make(cfg.get("task", "empty-goal"), action_space=cfg.get("action_space", "flat-unit"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="empty-goal")
    ap.add_argument("--num-env-runners", type=int, default=1)
    ap.add_argument("--num-envs-per-env-runner", type=int, default=4)
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--train-batch-size", type=int, default=4000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()

    import ray
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    # RAY_ADDRESS set: join that cluster; unset: start a local one.
    ray.init(address=os.environ.get("RAY_ADDRESS"), ignore_reinit_error=True)
    register_env("halffield", env_creator)
    config = (
        PPOConfig()
        .environment("halffield", env_config={"task": a.task, "action_space": "flat-unit"})
        .env_runners(
            num_env_runners=a.num_env_runners,
            num_envs_per_env_runner=a.num_envs_per_env_runner,
            num_cpus_per_env_runner=1,
        )
        .training(train_batch_size_per_learner=a.train_batch_size, minibatch_size=256, num_epochs=4, lr=3e-4)
        .debugging(seed=a.seed)
    )
    algo = config.build_algo() if hasattr(config, "build_algo") else config.build()
    t_start = time.perf_counter()
    last_steps = 0
    rows = []
    for it in range(1, a.iterations + 1):
        t0 = time.perf_counter()
        res = algo.train()
        dt = time.perf_counter() - t0
        runners = res.get("env_runners", {})
        steps = int(runners.get("num_env_steps_sampled_lifetime", res.get("num_env_steps_sampled_lifetime", 0)))
        timers = res.get("timers", {})
        sampling = timers.get("env_runner_sampling_timer")
        row = {
            "iteration": it,
            "env_steps": steps,
            "env_steps_per_s": round((steps - last_steps) / dt, 1),
            # The runners' share of the iteration (the learner's update is the rest).
            "sampling_seconds": round(sampling, 2) if sampling else None,
            "env_steps_per_sampling_s": round((steps - last_steps) / sampling, 1) if sampling else None,
            "learner_seconds": round(timers["learner_update_timer"], 2) if "learner_update_timer" in timers else None,
            "episode_return_mean": runners.get("episode_return_mean"),
            "seconds": round(dt, 2),
        }
        last_steps = steps
        rows.append(row)
        print(json.dumps(row), flush=True)
    total = time.perf_counter() - t_start
    # Iteration 1 includes the runners' warm-up: the steady rate is over the later iterations.
    later = rows[1:] or rows
    later_steps = later[-1]["env_steps"] - (rows[0]["env_steps"] if len(rows) > 1 else 0)
    later_s = sum(r["seconds"] for r in later)
    samp = [r["sampling_seconds"] for r in later if r["sampling_seconds"]]
    print(json.dumps({
        "summary": True, "task": a.task, "num_env_runners": a.num_env_runners,
        "iterations": a.iterations, "env_steps": last_steps, "seconds": round(total, 1),
        "env_steps_per_s": round(last_steps / total, 1),
        "env_steps_per_s_after_first": round(later_steps / later_s, 1) if later_s else None,
        "env_steps_per_sampling_s_after_first": round(later_steps / sum(samp), 1) if samp else None,
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "cluster_cpus": ray.cluster_resources().get("CPU"),
    }), flush=True)
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
