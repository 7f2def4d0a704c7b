"""The Gymnasium env: check_env on every preset and action space, spaces, episode endings, info,
seeding, and errors carrying the Rust message."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker

import halffield

MODES = ["parameterized", "parameterized-mid", "flat", "flat-unit", "discrete"]


def test_every_preset_is_registered_under_its_camelcase_id():
    expected = {
        "empty-goal": "halffield/EmptyGoal-v0",
        "against-keeper": "halffield/AgainstKeeper-v0",
        "against-keeper-easy": "halffield/AgainstKeeperEasy-v0",
        "penalty": "halffield/Penalty-v0",
        "2v2": "halffield/2v2-v0",
    }
    for task, env_id in expected.items():
        assert halffield.ENV_IDS[task] == env_id
    for env_id in halffield.ENV_IDS.values():
        assert env_id in gym.registry


@pytest.mark.parametrize("task", halffield.PRESETS)
@pytest.mark.filterwarnings("ignore::UserWarning")
def test_check_env_passes_on_every_preset(task):
    for mode in MODES:
        env = gym.make(halffield.ENV_IDS[task], action_space=mode, render_mode="rgb_array")
        # check_env's own render check also builds a "human" env, which needs a display:
        # the rgb_array check is run here, human mode in test_render.py.
        check_env(env.unwrapped, skip_render_check=True)
        if mode == "parameterized":
            env.reset(seed=0)
            env_render_passive_checker(env.unwrapped)
        env.close()


def test_spaces_follow_hfo():
    env = halffield.make("against-keeper")
    assert env.observation_space == gym.spaces.Box(-1.0, 1.0, (68,), np.float32)
    a = env.action_space
    assert isinstance(a, gym.spaces.Tuple) and a.spaces[0] == gym.spaces.Discrete(3)
    assert a.spaces[1].low.tolist() == [0.0, -180.0] and a.spaces[1].high.tolist() == [100.0, 180.0]
    assert a.spaces[2].shape == (1,) and a.spaces[3].shape == (2,)
    high = halffield.make("empty-goal", features="high")
    assert high.observation_space.dtype == np.float32
    assert float(high.observation_space.low[0]) == -2.0
    flat = halffield.make("empty-goal", action_space="flat").action_space
    assert flat.shape == (6,) and flat.low[0] == 0.0 and flat.high[0] == 2.0
    d = halffield.make("2v1", action_space="discrete")
    assert d.action_names == ["MOVE", "SHOOT", "DRIBBLE", "NOOP", "PASS(7)"]
    assert d.action_space == gym.spaces.Discrete(5)


@pytest.mark.parametrize("task", ["empty-goal", "against-keeper", "go-to-ball", "2v2"])
def test_rollouts_stay_in_bounds_and_keep_terminated_and_truncated_apart(task):
    env = halffield.make(task, action_space="flat")
    env.action_space.seed(0)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    endings = set()
    for _ in range(3000):
        obs, r, te, tr, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs), obs
        assert isinstance(r, float) and np.isfinite(r)
        assert not (te and tr)
        assert set(info["reward_terms"]) == {"move_to_ball", "kickable_bonus", "kick_to_goal", "end_of_trial", "total"}
        assert info["reward_terms"]["total"] == pytest.approx(r, rel=1e-6, abs=1e-6)
        if te or tr:
            endings.add((info["status_name"], bool(te)))
            # Terminal statuses map onto Gymnasium's flags as the HFO rules say.
            if info["status_name"] in ("GOAL", "CAPTURED_BY_DEFENSE", "OUT_OF_BOUNDS"):
                assert te
            if info["status_name"] == "OUT_OF_TIME":
                assert tr
            assert info["final_obs"].tobytes() == obs.tobytes()
            obs, info = env.reset()
            assert info["status_name"] == "IN_GAME"
        else:
            assert info["status_name"] == "IN_GAME"
    assert endings, "no episode ended in 3000 random steps"


def test_empty_goal_scored_by_a_scripted_chase_terminates_with_goal():
    """HFO's shoot-move agent (SHOOT when kickable, else MOVE) through the discrete space scores."""
    env = halffield.make("empty-goal", action_space="discrete")
    names = env.action_names
    obs, _ = env.reset(seed=0)
    goals = 0
    for _ in range(2000):
        kickable = obs[12] > 0  # low-level feature 12: self_kickable
        a = names.index("SHOOT") if kickable else names.index("MOVE")
        obs, r, te, tr, info = env.step(a)
        if te or tr:
            goals += info["status_name"] == "GOAL"
            assert info["success"] == (info["status_name"] == "GOAL")
            obs, _ = env.reset()
    assert goals >= 5


def test_seeded_resets_reproduce_bit_for_bit():
    def run(seed):
        env = halffield.make("against-keeper", action_space="flat-unit")
        env.action_space.seed(11)
        out = [env.reset(seed=seed)[0].tobytes()]
        for _ in range(300):
            o, r, te, tr, _ = env.step(env.action_space.sample())
            out.append(o.tobytes() + np.float32(r).tobytes())
            if te or tr:
                out.append(env.reset()[0].tobytes())
        return out

    assert run(5) == run(5)
    assert run(5) != run(6)


def test_task_options_and_toml_files(tmp_path):
    env = halffield.make("empty-goal", defense_npcs=1, npc={"goalie_noop_prob": 0.5})
    assert env.observation_space.shape == (68,)
    assert "goalie_noop_prob = 0.5" in env.task_toml
    path = tmp_path / "task.toml"
    path.write_text(halffield.task_toml("penalty"))
    env = halffield.make(str(path))
    assert "ThesisPenalty" in env.task_toml or "thesis-penalty" in env.task_toml


@pytest.mark.parametrize(
    "call,message",
    [
        (lambda: halffield.make("nonsense"), "unknown task `nonsense`"),
        (lambda: halffield.make("empty-goal", bogus=1), "unknown task option `bogus`"),
        (lambda: halffield.make("empty-goal", npc={"goalie_noop_prob": 2.0}), "goalie_noop_prob must be in"),
        (lambda: halffield.make("empty-goal", reward="bogus"), "unknown variant"),
        (lambda: halffield.make("empty-goal", action_space="continuous"), "unknown action_space `continuous`"),
        (lambda: halffield.make("empty-goal", render_mode="ascii"), "unknown render_mode"),
        (lambda: halffield.make("2v2", offense_agents=2, offense_npcs=0), "controlled agents"),
        (lambda: halffield.make("/nonexistent/task.toml"), "cannot read task file"),
        (lambda: halffield.make("11v0"), "unknown task `11v0`"),
    ],
)
def test_bad_arguments_raise_with_the_rust_message(call, message):
    with pytest.raises(halffield.HalffieldError, match=message):
        call()
    assert issubclass(halffield.HalffieldError, ValueError)


def test_bad_actions_raise_with_the_rust_message():
    env = halffield.make("empty-goal")
    with pytest.raises(halffield.HalffieldError, match="call reset"):
        env.step((0, [50.0, 0.0], [0.0], [0.0, 0.0]))
    env.reset(seed=0)
    with pytest.raises(halffield.HalffieldError, match=r"action kind 3 is out of range \(0..3\)"):
        env.step((3, [50.0, 0.0], [0.0], [0.0, 0.0]))
    with pytest.raises(halffield.HalffieldError, match="parameter `power` is NaN"):
        env.step((0, [np.nan, 0.0], [0.0], [0.0, 0.0]))
    with pytest.raises(halffield.HalffieldError, match="parameter values"):
        env.step((0, [50.0], [0.0], [0.0, 0.0]))
    flat = halffield.make("empty-goal", action_space="flat")
    flat.reset(seed=0)
    with pytest.raises(halffield.HalffieldError, match="must be finite"):
        flat.step(np.array([np.inf, 0, 0, 0, 0, 0]))
    d = halffield.make("empty-goal", action_space="discrete")
    d.reset(seed=0)
    with pytest.raises(halffield.HalffieldError, match="out of range"):
        d.step(17)
