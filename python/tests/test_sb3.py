"""A short Stable-Baselines3 run: SB3's env checker and PPO train and predict on the flat space.
(Skipped where SB3 is not installed; .ci/run installs it.)"""

import numpy as np
import pytest

import halffield

sb3 = pytest.importorskip("stable_baselines3")


def test_sb3_check_env_and_a_short_ppo_run():
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    check_env(halffield.make("empty-goal", action_space="flat-unit"), warn=True)
    venv = make_vec_env(lambda: halffield.make("empty-goal", action_space="flat-unit"), n_envs=2, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=128, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=1024)
    assert model.num_timesteps >= 1024
    # SB3's Monitor wrote its episode records (our info must not clash with its "episode" key).
    env = halffield.make("empty-goal", action_space="flat-unit")
    obs, _ = env.reset(seed=0)
    act, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(act.astype(np.float32))
    env.step(act)


def _example(name):
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_sb3_hybrid_head_log_prob_is_the_kind_plus_its_own_parameters():
    """examples/python/sb3_ppo.py's parameterized head: samples write the kind's centre into slot
    0 (which the env decodes back to that kind), the log-probability is log p(k) plus the Gaussian
    log-densities of kind k's slots only (closed form), and PPO trains and predicts with it."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    ex = _example("sb3_ppo")
    venv = make_vec_env(lambda: halffield.make("empty-goal", action_space="flat-unit"), n_envs=2, seed=0)
    model = PPO(ex.hybrid_policy_class(), venv, n_steps=128, batch_size=64, n_epochs=1, seed=0,
                device="cpu", policy_kwargs={"net_arch": [32, 32], "log_std_init": -0.5})
    pol = model.policy
    obs = torch.as_tensor(np.stack([venv.observation_space.sample() for _ in range(64)]))
    with torch.no_grad():
        dist = pol.get_distribution(obs)
        acts = dist.get_actions()
        lp = dist.log_prob(acts)
        logits = pol.action_net(pol.mlp_extractor.forward_actor(pol.extract_features(obs)))
    kinds = torch.clamp(torch.round(acts[:, 0] + 1), 0, 2).long()
    assert set(acts[:, 0].tolist()) <= set(ex.KIND_CENTRES)
    logp_k = torch.log_softmax(logits[:, :3], dim=1)[torch.arange(64), kinds]
    std = pol.log_std.detach().exp()
    for i in range(64):
        want = float(logp_k[i])
        for s in ex.PARAM_SLOTS[int(kinds[i])]:
            x, m = float(acts[i, 1 + s]), float(logits[i, 3 + s])
            want += -0.5 * ((x - m) / float(std[s])) ** 2 - np.log(float(std[s])) - 0.5 * np.log(2 * np.pi)
        assert abs(float(lp[i]) - want) < 1e-4
    model.learn(total_timesteps=512)
    env = halffield.make("empty-goal", action_space="flat-unit")
    o, _ = env.reset(seed=0)
    act, _ = model.predict(o, deterministic=True)
    assert act[0] in ex.KIND_CENTRES
    env.step(act)
