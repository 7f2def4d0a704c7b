"""PettingZoo: parallel_api_test on NvM games with agents on either side; roles and errors."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import halffield


@pytest.mark.parametrize(
    "task,n,m,action_space",
    [
        ("empty-goal", 1, 0, "parameterized"),
        ("2v2", 2, 2, "parameterized"),
        ("2v2", 1, 1, "discrete"),
        ("3v3", 2, 1, "flat-unit"),
        ("against-keeper", 1, 1, "flat"),
    ],
)
def test_parallel_api_test_passes(task, n, m, action_space):
    env = halffield.parallel_env(task, offense_agents=n, defense_agents=m, action_space=action_space)
    assert len(env.possible_agents) == n + m
    parallel_api_test(env, num_cycles=400)


def test_agents_have_their_own_observations_and_action_tables():
    env = halffield.parallel_env("2v2", offense_agents=2, defense_agents=1, action_space="discrete")
    assert env.possible_agents == ["offense_7", "offense_11", "defense_2"]
    assert env.action_names["offense_11"][:4] == ["MOVE", "SHOOT", "DRIBBLE", "NOOP"]
    assert env.action_names["defense_2"][:2] == ["MOVE", "GO_TO_BALL"]
    obs, infos = env.reset(seed=4)
    for _ in range(5):
        obs, rew, te, tr, infos = env.step({a: 0 for a in env.agents})
    assert obs["offense_7"].tobytes() != obs["offense_11"].tobytes()
    assert set(infos["defense_2"]) >= {"status", "status_name", "reward_terms"}


def test_an_episode_ends_for_every_agent_at_once():
    env = halffield.parallel_env("1v1", offense_agents=1, defense_agents=1, action_space="flat")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        acts = {a: rng.uniform(env.action_space(a).low, env.action_space(a).high) for a in env.agents}
        obs, rew, te, tr, infos = env.step(acts)
        if any(te.values()) or any(tr.values()):
            assert len(set(te.values())) == 1 and len(set(tr.values())) == 1
            assert env.agents == []
            with pytest.raises(halffield.HalffieldError, match="reset"):
                env.step(acts)
            return
    pytest.fail("no episode ended")


def test_parallel_env_bad_arguments():
    with pytest.raises(halffield.HalffieldError, match="cannot control 3 offense"):
        halffield.parallel_env("2v2", offense_agents=3)
    with pytest.raises(halffield.HalffieldError, match="at least one controlled agent"):
        halffield.parallel_env("2v2", offense_agents=0, defense_agents=0)
    with pytest.raises(halffield.HalffieldError, match="different sizes"):
        halffield.parallel_env("2v1", offense_agents=1, defense_agents=1, features="high")
    env = halffield.parallel_env("2v2", offense_agents=2)
    env.reset(seed=0)
    with pytest.raises(halffield.HalffieldError, match="no action for agents"):
        env.step({"offense_7": env.action_space("offense_7").sample()})
