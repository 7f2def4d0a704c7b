"""halffield: RoboCup 2D Half Field Offense as Gymnasium and PettingZoo environments.

# How it works
The simulation, HFO's features, actions and rewards and the Agent2D-like scripted players are the
Rust library ``halffield`` (in process, seeded, bit-for-bit deterministic), reached through the
extension module ``halffield._native``. This package puts Gymnasium 1.x and PettingZoo faces on it:

* :func:`make` / :class:`HalffieldEnv`: one task, one controlled agent (``gymnasium.Env``);
  registered as ``halffield/<Task>-v0`` (``halffield/EmptyGoal-v0``, ``halffield/2v2-v0``, ...).
* :func:`make_vec` / :class:`HalffieldVectorEnv`: N envs stepped in Rust
  (``gymnasium.vector.VectorEnv``), also ``gymnasium.make_vec(id, num_envs=N,
  vectorization_mode="vector_entry_point")``.
* :func:`parallel_env`: PettingZoo ``ParallelEnv`` with several controlled agents on either side.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from . import _native
from ._common import ACTION_SPACES, HalffieldError
from .env import HalffieldEnv
from .vector import HalffieldVectorEnv

__all__ = [
    "ACTION_SPACES",
    "ENV_IDS",
    "PRESETS",
    "HalffieldEnv",
    "HalffieldError",
    "HalffieldVectorEnv",
    "child_seed",
    "env_id",
    "make",
    "make_vec",
    "parallel_env",
    "task_toml",
]

#: Named presets of the library, then the NvM games registered with Gymnasium.
PRESETS = tuple(_native.presets()) + ("1v1", "2v1", "2v2", "3v3", "4v4")

child_seed = _native.child_seed


def env_id(task: str) -> str:
    """The Gymnasium id of a preset: ``"against-keeper-easy"`` -> ``"halffield/AgainstKeeperEasy-v0"``."""
    return "halffield/" + "".join(w[:1].upper() + w[1:] for w in task.split("-")) + "-v0"


def task_toml(task: str = "empty-goal", **task_options: Any) -> str:
    """The task (preset or TOML path) with the options applied, as TOML (what the env runs)."""
    from ._common import build_task_toml

    return build_task_toml(task, task_options)


def make(task: str = "empty-goal", **options: Any) -> HalffieldEnv:
    """A :class:`HalffieldEnv` (options: ``action_space``, ``render_mode``, task fields)."""
    return HalffieldEnv(task, **options)


def make_vec(task: str = "empty-goal", num_envs: int = 1, **options: Any) -> HalffieldVectorEnv:
    """A :class:`HalffieldVectorEnv` of ``num_envs`` envs (``autoreset_mode``, ``threads``, ...)."""
    return HalffieldVectorEnv(task, num_envs, **options)


def parallel_env(task: str = "empty-goal", offense_agents: int = 1, defense_agents: int = 0, **options: Any):
    """A PettingZoo ``ParallelEnv`` (see :mod:`halffield.multiagent`)."""
    from .multiagent import HalffieldParallelEnv

    return HalffieldParallelEnv(task, offense_agents=offense_agents, defense_agents=defense_agents, **options)


ENV_IDS = {}
for _task in PRESETS:
    _id = env_id(_task)
    ENV_IDS[_task] = _id
    if _id not in gym.registry:
        gym.register(
            id=_id,
            entry_point="halffield.env:HalffieldEnv",
            vector_entry_point="halffield.vector:HalffieldVectorEnv",
            kwargs={"task": _task},
            disable_env_checker=False,
        )
