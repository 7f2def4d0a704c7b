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
