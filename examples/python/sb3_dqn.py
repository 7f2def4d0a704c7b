"""Stable-Baselines3 DQN on halffield's empty-goal task with HFO's high-level actions.

    pip install ./python stable-baselines3
    python examples/python/sb3_dqn.py --timesteps 200000 --eval-episodes 200

``action_space="discrete"``: HFO's high-level actions (MOVE, SHOOT, DRIBBLE, NOOP; PASS(k) with
teammates), each carried out by the Agent2D-like skills (MOVE intercepts the ball when the agent
is the fastest to it, SHOOT kicks at the best course into the goal, DRIBBLE carries the ball
towards it). This is the setting of the HFO paper's learners (Hausknecht et al. 2016, SARSA on
high-level actions) and of the DQN baselines on HFO that followed; the reward is the task's
(for empty-goal the Hausknecht-Stone shaping: move to the ball, kick to the goal, goal). DQN
here is SB3's default MLP Q-network over the 59 low-level features, an epsilon-greedy schedule
over the first 20 % of the budget, a 100k replay buffer.

The greedy policy is evaluated on fresh seeds and one JSON line is printed (as sb3_ppo.py).
"""

import argparse
import json
import time

from sb3_ppo import evaluate, result_fields, sb3_kwargs, timed_learn

import halffield


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="empty-goal")
    ap.add_argument("--timesteps", type=int, default=200_000)
    ap.add_argument("--num-envs", type=int, default=4)
    ap.add_argument("--eval-episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--lr", type=float, default=5e-4)
    ap.add_argument("--gamma", type=float, default=0.99)
    ap.add_argument("--exploration-fraction", type=float, default=0.2)
    ap.add_argument("--net", default="64,64", help="hidden layer widths")
    ap.add_argument("--progress-every", type=int, default=20_000)
    ap.add_argument("--save", default=None, help="save the model here (.zip)")
    a = ap.parse_args()

    import torch
    from stable_baselines3 import DQN
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    venv = make_vec_env(
        lambda: halffield.make(a.task, action_space="discrete"), n_envs=a.num_envs, seed=a.seed
    )
    net = [int(w) for w in a.net.split(",")]
    model = DQN(
        "MlpPolicy",
        venv,
        learning_rate=a.lr,
        buffer_size=100_000,
        learning_starts=2_000,
        batch_size=64,
        gamma=a.gamma,
        train_freq=4,
        gradient_steps=1,
        target_update_interval=1_000,
        exploration_fraction=a.exploration_fraction,
        exploration_final_eps=0.02,
        policy_kwargs={"net_arch": net},
        **sb3_kwargs(a.seed),
    )
    train_s = timed_learn(model, a)
    t1 = time.perf_counter()
    goals, steps_to_goal = evaluate(model, a.task, "discrete", a.eval_episodes)
    print(json.dumps({
        "task": a.task, "algo": "sb3-dqn", "action_space": "discrete",
        "timesteps": a.timesteps, "num_envs": a.num_envs, "lr": a.lr, "net": net, "seed": a.seed,
        **result_fields(a.timesteps, train_s, t1, goals, steps_to_goal, a.eval_episodes),
    }), flush=True)


if __name__ == "__main__":
    main()
