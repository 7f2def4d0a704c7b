"""`HalffieldVectorEnv`: N envs of one task as a ``gymnasium.vector.VectorEnv``, stepped in Rust.

# How it works
The native batch keeps every env in Rust; ``step`` hands it the whole batch of actions as two
arrays (an int64 ``kind`` per env and a float64 parameter row), and Rust writes observations,
rewards, ``terminated``/``truncated`` and statuses into numpy arrays this object owns (in place),
with the GIL released, so there is no Python loop over envs. With ``copy=True`` (the default, as
Gymnasium's own vector envs) ``step``/``reset`` return copies of those buffers; with
``copy=False`` they return the buffers themselves, overwritten by the next call.

Autoreset (``metadata["autoreset_mode"]``):

* ``"next-step"`` (default; Gymnasium 1.x's ``AutoresetMode.NEXT_STEP``): the step that ends env
  ``i``'s episode returns its terminal observation with ``terminated[i]`` or ``truncated[i]``; on
  the next ``step`` env ``i`` ignores its action, resets, and returns the new episode's first
  observation with reward 0 and both flags false. Identical, bit for bit, to a loop of
  ``HalffieldEnv`` that calls ``reset()`` after every episode (``tests/test_vector.py``).
* ``"same-step"`` (``AutoresetMode.SAME_STEP``): the ending step returns the next episode's first
  observation, and the terminal one is in ``info["final_obs"][i]`` (``info["_final_obs"][i]``
  true).

Both modes are the Rust ``hfo::VecEnv`` (``Autoreset::NextStep`` / ``Autoreset::SameStep``);
``threads=T`` splits the envs over its T persistent threads (the calling one and T - 1 workers),
with the same results, bit for bit, for any T.

Env ``i`` of ``reset(seed=s)`` is seeded ``halffield.child_seed(s, i)``; ``reset()`` without a
seed first draws ``s`` from the OS's entropy.

``info`` always has ``status`` (int8, HFO's numbering) and ``success`` (bool) per env, each with
its Gymnasium ``_``-mask.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium.vector.utils import batch_space

from . import _native
from ._common import HalffieldError, build_task_toml, encode_batch, observation_space
from ._common import action_space as make_action_space

try:  # Gymnasium >= 1.1
    from gymnasium.vector import AutoresetMode

    _MODES = {"next-step": AutoresetMode.NEXT_STEP, "same-step": AutoresetMode.SAME_STEP}
except ImportError:  # Gymnasium 1.0 used strings
    _MODES = {"next-step": "NextStep", "same-step": "SameStep"}


class HalffieldVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` envs of ``task`` (one controlled agent each); see the module docs.

    Args: as :class:`halffield.HalffieldEnv`, plus ``num_envs``, ``autoreset_mode``
    (``"next-step"`` or ``"same-step"``), ``threads`` and ``copy``.
    """

    def __init__(
        self,
        task: str = "empty-goal",
        num_envs: int = 1,
        *,
        action_space: str = "parameterized",
        autoreset_mode: str = "next-step",
        threads: int = 1,
        copy: bool = True,
        render_mode: Optional[str] = None,
        **task_options: Any,
    ):
        if autoreset_mode not in _MODES:
            raise HalffieldError(
                f"unknown autoreset_mode {autoreset_mode!r}: 'next-step' or 'same-step'"
            )
        if render_mode is not None:
            raise HalffieldError("the vector env does not render; use halffield.make(..., render_mode=...)")
        if not isinstance(num_envs, int) or num_envs < 1:
            raise HalffieldError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.task_toml = build_task_toml(task, task_options)
        self._native = _native.NativeVecEnv(
            self.task_toml, action_space, num_envs, autoreset_mode, int(threads)
        )
        if self._native.agents() != 1:
            raise HalffieldError(
                f"task {task!r} has {self._native.agents()} controlled agents; the vector env "
                "controls one per env (use halffield.parallel_env for several)"
            )
        probe = _native.NativeEnv(self.task_toml, action_space)
        self.num_envs = num_envs
        self.metadata = {"autoreset_mode": _MODES[autoreset_mode], "render_modes": []}
        self.render_mode = None
        self.single_observation_space = observation_space(probe)
        self.single_action_space = make_action_space(probe, action_space)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._mode = action_space
        self._width = probe.param_width()
        self._copy = copy
        self._same_step = autoreset_mode == "same-step"
        dim = probe.obs_dim()
        n = num_envs
        self._obs = np.zeros((n, dim), dtype=np.float32)
        self._final = np.zeros((n, dim), dtype=np.float32)
        self._rew = np.zeros((n, 1), dtype=np.float32)
        self._term = np.zeros(n, dtype=np.bool_)
        self._trunc = np.zeros(n, dtype=np.bool_)
        self._status = np.zeros(n, dtype=np.int8)
        self._success = np.zeros(n, dtype=np.bool_)
        self._all = np.ones(n, dtype=np.bool_)

    @property
    def threads(self) -> int:
        """Threads stepping the envs."""
        return self._native.threads()

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        del options  # halffield's reset takes no options (accepted for API compatibility)
        if seed is None:
            seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))
        elif not isinstance(seed, (int, np.integer)) or seed < 0:
            raise HalffieldError(
                f"seed must be one integer ≥ 0 (env i gets halffield.child_seed(seed, i)), got {seed!r}"
            )
        self._native.reset(int(seed), self._obs, self._status)
        info = {"status": self._status.copy(), "_status": self._all.copy()}
        return (self._obs.copy() if self._copy else self._obs), info

    def step(self, actions):
        kinds, params = encode_batch(self._mode, actions, self.num_envs, self._width)
        self._native.step(
            kinds,
            params,
            self._obs,
            self._rew,
            self._term,
            self._trunc,
            self._status,
            self._success,
            self._final,
        )
        c = self._copy
        info = {
            "status": self._status.copy() if c else self._status,
            "_status": self._all,
            "success": self._success.copy() if c else self._success,
            "_success": self._all,
        }
        if self._same_step:
            done = self._term | self._trunc
            if done.any():
                info["final_obs"] = self._final.copy()
                info["_final_obs"] = done
        rew = self._rew[:, 0]
        return (
            self._obs.copy() if c else self._obs,
            rew.copy() if c else rew,
            self._term.copy() if c else self._term,
            self._trunc.copy() if c else self._trunc,
            info,
        )
