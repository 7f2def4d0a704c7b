"""Stable-Baselines3 PPO on halffield's empty-goal task with the flat action space.

    pip install ./python stable-baselines3
    python examples/python/sb3_ppo.py --timesteps 1000000 --eval-episodes 200

The action is gym-soccer's flat vector scaled to [-1, 1]^6 (``action_space="flat-unit"``): slot 0
picks DASH / TURN / KICK (thirds of [-1, 1]), slots 1-5 are their parameters. SB3's own
``DummyVecEnv`` runs ``--num-envs`` single Gymnasium envs (SB3 has its own VecEnv API, with
same-step autoreset). At the end the deterministic policy is evaluated on fresh seeded episodes
and one JSON line is printed: success rate (GOAL), its Wilson 95 % interval, training time.
"""

import argparse
import json
import math
import time

import numpy as np

import halffield


def wilson(k, n, z=1.96):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = p + z * z / (2 * n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return ((c - h) / d, (c + h) / d)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="empty-goal")
    ap.add_argument("--timesteps", type=int, default=1_000_000)
    ap.add_argument("--num-envs", type=int, default=8)
    ap.add_argument("--eval-episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-steps", type=int, default=512, help="rollout length per env")
    ap.add_argument("--n-epochs", type=int, default=10)
    ap.add_argument("--batch-size", type=int, default=512)
    ap.add_argument("--ent-coef", type=float, default=0.0)
    ap.add_argument("--gamma", type=float, default=0.99)
    ap.add_argument("--save", default=None, help="save the model here (.zip)")
    a = ap.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    venv = make_vec_env(
        lambda: halffield.make(a.task, action_space="flat-unit"), n_envs=a.num_envs, seed=a.seed
    )
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=a.n_steps,
        batch_size=a.batch_size,
        n_epochs=a.n_epochs,
        learning_rate=3e-4,
        gamma=a.gamma,
        gae_lambda=0.95,
        ent_coef=a.ent_coef,
        policy_kwargs={"net_arch": [256, 256]},
        seed=a.seed,
        verbose=0,
        device="cpu",
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.timesteps)
    train_s = time.perf_counter() - t0
    if a.save:
        model.save(a.save)

    env = halffield.make(a.task, action_space="flat-unit")
    goals, steps_to_goal = 0, []
    # Deterministic policy (the Gaussian's mean), fresh seeds.
    for ep in range(a.eval_episodes):
        obs, _ = env.reset(seed=10_000 + ep)
        n = 0
        while True:
            act, _ = model.predict(obs, deterministic=True)
            obs, _, te, tr, info = env.step(act)
            n += 1
            if te or tr:
                if info["status_name"] == "GOAL":
                    goals += 1
                    steps_to_goal.append(n)
                break
    lo, hi = wilson(goals, a.eval_episodes)
    print(json.dumps({
        "task": a.task, "algo": "sb3-ppo", "action_space": "flat-unit", "timesteps": a.timesteps,
        "train_seconds": round(train_s, 1), "steps_per_s": round(a.timesteps / train_s),
        "eval_episodes": a.eval_episodes, "success_rate": goals / a.eval_episodes,
        "wilson95": [round(lo, 3), round(hi, 3)],
        "avg_steps_to_goal": round(float(np.mean(steps_to_goal)), 1) if steps_to_goal else None,
    }))


if __name__ == "__main__":
    main()
