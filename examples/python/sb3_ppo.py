"""Stable-Baselines3 PPO on halffield's empty-goal task with the flat action space.

    pip install ./python stable-baselines3
    python examples/python/sb3_ppo.py --timesteps 1000000 --eval-episodes 200

The action is gym-soccer's flat vector scaled to [-1, 1]^6 (``action_space="flat-unit"``): slot 0
picks DASH / TURN / KICK (thirds of [-1, 1]), slots 1-5 are their parameters. SB3's own
``DummyVecEnv`` runs ``--num-envs`` single Gymnasium envs (SB3 has its own VecEnv API, with
same-step autoreset), wrapped in SB3's ``VecNormalize`` (running mean/std of the observations and
of the discounted return) unless ``--no-normalize``. The defaults are the Rust learner's PPO
settings (``src/learn``: 16 envs x 128 steps, minibatch 256, 4 epochs, lambda 0.9, entropy 1e-3,
[128, 128], initial action std 0.5, learning rate annealed to 0), which is what made SB3 learn
the task (see the README's table for what each change did).

At the end the deterministic policy (the most likely kind, the Gaussians' means) is evaluated on
``--eval-episodes`` consecutive trials of a match seeded 10000 (with the observation statistics
frozen) and one JSON line is printed: success rate (GOAL), its Wilson 95 % interval, steps to
goal, training time.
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


def evaluate(model, task, action_space, episodes, obs_norm=None, seed=10_000):
    """Greedy episodes: one match from ``seed`` (not a training seed), ``episodes`` consecutive
    trials (``reset()`` between them), HFO's protocol and ``halffield eval``'s; ``obs_norm(obs)``
    applies the frozen VecNormalize statistics."""
    env = halffield.make(task, action_space=action_space)
    goals, steps_to_goal = 0, []
    for ep in range(episodes):
        obs, _ = env.reset(seed=seed) if ep == 0 else env.reset()
        n = 0
        while True:
            o = obs_norm(obs) if obs_norm is not None else obs
            act, _ = model.predict(o, deterministic=True)
            obs, _, te, tr, info = env.step(act)
            n += 1
            if te or tr:
                if info["status_name"] == "GOAL":
                    goals += 1
                    steps_to_goal.append(n)
                break
    return goals, steps_to_goal


# flat-unit slot 0 is rounded after mapping [-1, 1] onto [0, 2]: DASH below -0.5, TURN up to 0.5,
# KICK above. The hybrid policy writes each kind's centre; PARAM_SLOTS[k] are kind k's parameter
# slots among slots 1-5 (dash power, dash direction | turn direction | kick power, kick direction).
KIND_CENTRES = (-1.0, 0.0, 1.0)
PARAM_SLOTS = ((0, 1), (2,), (3, 4))


def hybrid_policy_class():
    """SB3's ``ActorCriticPolicy`` with a parameterized-action head on the flat-unit ``Box(6)``.

    SB3's default for a ``Box`` is a diagonal Gaussian over all 6 slots, which is a poor fit for
    gym-soccer's flat layout: the action kind is a Gaussian thresholded into DASH / TURN / KICK
    (with the mean at 0 and std 0.5, 68 % of the samples TURN, and once the mean moves the other
    kinds are rarely tried), and every step's log-probability also carries the 3-4 parameters the
    chosen kind ignores, which only add noise to PPO's ratio. This head is instead what the
    Rust learner's PPO uses (``src/learn/dist.rs``; the PA-DDPG / H-PPO parameterization): a
    softmax over the 3 kinds, one Gaussian per parameter slot (state-independent std, as SB3's),
    the log-probability of ``(k, x)`` = log p(k) + the Gaussian log-densities of kind k's slots
    only, the entropy = H(kinds) + sum_k p(k) H(kind k's slots). Samples are written back into
    the Box (slot 0 = kind k's centre), so the env, the rollout buffer and ``predict`` are SB3's.
    """
    import torch as th
    from torch import nn
    from stable_baselines3.common.distributions import Distribution
    from stable_baselines3.common.policies import ActorCriticPolicy

    class FlatHybridDistribution(Distribution):
        def __init__(self):
            super().__init__()
            mask = th.zeros(3, 5)
            for k, slots in enumerate(PARAM_SLOTS):
                mask[k, list(slots)] = 1.0
            self.mask = mask
            self.centres = th.tensor(KIND_CENTRES)

        def proba_distribution_net(self, latent_dim, log_std_init=0.0):
            return nn.Linear(latent_dim, 3 + 5), nn.Parameter(th.ones(5) * log_std_init)

        def proba_distribution(self, head, log_std):
            self.kinds = th.distributions.Categorical(logits=head[:, :3])
            mean = head[:, 3:]
            self.params = th.distributions.Normal(mean, log_std.exp().expand_as(mean))
            return self

        @staticmethod
        def kind_of(actions):
            return th.clamp(th.round(actions[:, 0] + 1.0), 0, 2).long()

        def log_prob(self, actions):
            k = self.kind_of(actions)
            lp = self.params.log_prob(actions[:, 1:]) * self.mask.to(actions.device)[k]
            return self.kinds.log_prob(k) + lp.sum(dim=1)

        def entropy(self):
            h = self.kinds.probs @ self.mask.to(self.kinds.probs.device)  # P(slot is used)
            return self.kinds.entropy() + (h * self.params.entropy()).sum(dim=1)

        def _join(self, k, x):
            return th.cat([self.centres.to(x.device)[k].unsqueeze(1), x], dim=1)

        def sample(self):
            return self._join(self.kinds.sample(), self.params.sample())

        def mode(self):
            return self._join(th.argmax(self.kinds.probs, dim=1), self.params.mean)

        def actions_from_params(self, head, log_std, deterministic=False):
            self.proba_distribution(head, log_std)
            return self.get_actions(deterministic=deterministic)

        def log_prob_from_params(self, head, log_std):
            actions = self.actions_from_params(head, log_std)
            return actions, self.log_prob(actions)

    class FlatHybridPolicy(ActorCriticPolicy):
        def _build(self, lr_schedule):
            super()._build(lr_schedule)  # SB3's Gaussian head, replaced here
            self.action_dist = FlatHybridDistribution()
            self.action_net, self.log_std = self.action_dist.proba_distribution_net(
                self.mlp_extractor.latent_dim_pi, self.log_std_init
            )
            if self.ortho_init:
                self.action_net.apply(lambda m: self.init_weights(m, gain=0.01))
            self.optimizer = self.optimizer_class(
                self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
            )

        def _get_action_dist_from_latent(self, latent_pi):
            return self.action_dist.proba_distribution(self.action_net(latent_pi), self.log_std)

    return FlatHybridPolicy


def sb3_kwargs(seed):
    """``seed``, ``verbose=0`` and ``device="cpu"`` for an SB3 model's constructor."""
    return {"seed": seed, "verbose": 0, "device": "cpu"}


def timed_learn(model, a):
    """``model.learn`` for ``a.timesteps`` with the :func:`progress` callback every
    ``a.progress_every`` steps, then ``model.save(a.save)`` when ``a.save`` is set; the seconds
    the learning took."""
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.timesteps, callback=progress(a.progress_every, t0))
    train_s = time.perf_counter() - t0
    if a.save:
        model.save(a.save)
    return train_s


def result_fields(timesteps, train_s, eval_t0, goals, steps_to_goal, episodes):
    """The closing fields of every example's JSON line: training time and speed, then the
    evaluation (started at ``eval_t0``) of ``episodes`` greedy episodes with ``goals`` goals."""
    lo, hi = wilson(goals, episodes)
    return {
        "train_seconds": round(train_s, 1), "steps_per_s": round(timesteps / train_s),
        "eval_seconds": round(time.perf_counter() - eval_t0, 1),
        "eval_episodes": episodes, "success_rate": goals / episodes,
        "wilson95": [round(lo, 3), round(hi, 3)],
        "avg_steps_to_goal": round(float(np.mean(steps_to_goal)), 1) if steps_to_goal else None,
    }


def progress(every, t0):
    """An SB3 callback printing the success rate of the last 100 training episodes (SB3's
    ``ep_success_buffer``, filled from our ``info["is_success"]``) every ``every`` steps."""
    if not every:
        return None
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = every

        def _on_step(self):
            if self.num_timesteps >= self.next:
                self.next += every
                buf = self.model.ep_success_buffer
                rate = float(np.mean(buf)) if len(buf) else float("nan")
                print(json.dumps({"timesteps": self.num_timesteps, "train_success_100": rate,
                                  "seconds": round(time.perf_counter() - t0, 1)}), flush=True)
            return True

    return Progress()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="empty-goal")
    ap.add_argument("--action-space", default="flat-unit", choices=["flat-unit", "flat", "discrete"])
    ap.add_argument("--policy", default="hybrid", choices=["hybrid", "gaussian"],
                    help="flat-unit only: the parameterized head (default) or SB3's diagonal Gaussian")
    ap.add_argument("--timesteps", type=int, default=1_000_000)
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--eval-episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-steps", type=int, default=128, help="rollout length per env")
    ap.add_argument("--n-epochs", type=int, default=4)
    ap.add_argument("--batch-size", type=int, default=256)
    ap.add_argument("--lr", type=float, default=3e-4)
    ap.add_argument("--no-anneal", action="store_true", help="constant learning rate")
    ap.add_argument("--ent-coef", type=float, default=1e-3)
    ap.add_argument("--gamma", type=float, default=0.99)
    ap.add_argument("--gae-lambda", type=float, default=0.9)
    ap.add_argument("--log-std-init", type=float, default=math.log(0.5))
    ap.add_argument("--net", default="128,128", help="hidden layer widths")
    ap.add_argument("--no-normalize", action="store_true", help="no VecNormalize")
    ap.add_argument("--no-norm-reward", action="store_true", help="VecNormalize of observations only")
    ap.add_argument("--progress-every", type=int, default=50_000, help="print the training success rate (0: off)")
    ap.add_argument("--save", default=None, help="save the model here (.zip)")
    a = ap.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    venv = make_vec_env(
        lambda: halffield.make(a.task, action_space=a.action_space), n_envs=a.num_envs, seed=a.seed
    )
    if not a.no_normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=not a.no_norm_reward, gamma=a.gamma)
    net = [int(w) for w in a.net.split(",")]
    policy_kwargs = {"net_arch": net}
    if a.action_space != "discrete":
        policy_kwargs["log_std_init"] = a.log_std_init
    lr = a.lr if a.no_anneal else (lambda progress: a.lr * progress)
    hybrid = a.policy == "hybrid" and a.action_space == "flat-unit"
    model = PPO(
        hybrid_policy_class() if hybrid else "MlpPolicy",
        venv,
        n_steps=a.n_steps,
        batch_size=a.batch_size,
        n_epochs=a.n_epochs,
        learning_rate=lr,
        gamma=a.gamma,
        gae_lambda=a.gae_lambda,
        ent_coef=a.ent_coef,
        max_grad_norm=0.5,
        policy_kwargs=policy_kwargs,
        **sb3_kwargs(a.seed),
    )
    train_s = timed_learn(model, a)
    if a.save and not a.no_normalize:
        venv.save(a.save + ".vecnormalize.pkl")

    obs_norm = None
    if not a.no_normalize:
        venv.training = False
        obs_norm = venv.normalize_obs
    t1 = time.perf_counter()
    goals, steps_to_goal = evaluate(model, a.task, a.action_space, a.eval_episodes, obs_norm)
    print(json.dumps({
        "task": a.task, "algo": "sb3-ppo", "action_space": a.action_space,
        "policy": "hybrid" if hybrid else "sb3-default",
        "timesteps": a.timesteps, "num_envs": a.num_envs, "n_steps": a.n_steps,
        "batch_size": a.batch_size, "n_epochs": a.n_epochs, "gae_lambda": a.gae_lambda,
        "ent_coef": a.ent_coef, "log_std_init": round(a.log_std_init, 3), "net": net,
        "normalize": not a.no_normalize, "norm_reward": not (a.no_normalize or a.no_norm_reward),
        "anneal": not a.no_anneal, "seed": a.seed,
        **result_fields(a.timesteps, train_s, t1, goals, steps_to_goal, a.eval_episodes),
    }), flush=True)


if __name__ == "__main__":
    main()
