"""The vector env: equal, bit for bit, to a loop of single envs; autoreset contracts; buffers."""

import gymnasium as gym
import numpy as np
import pytest

import halffield


def _actions(space, steps, seed):
    space.seed(seed)
    return [space.sample() for _ in range(steps)]


def _single_loop(task, n, root, acts, action_space, **opts):
    """Reference: n HalffieldEnv, env i reset from child_seed(root, i), reset() after each episode
    on the next step (Gymnasium's next-step autoreset), written as a plain Python loop."""
    envs = [halffield.make(task, action_space=action_space, **opts) for _ in range(n)]
    obs = np.stack([e.reset(seed=halffield.child_seed(root, i))[0] for i, e in enumerate(envs)])
    pending = [False] * n
    out = []
    for a in acts:
        o = np.zeros_like(obs)
        r = np.zeros(n, np.float32)
        te = np.zeros(n, bool)
        tr = np.zeros(n, bool)
        for i, e in enumerate(envs):
            if pending[i]:
                o[i] = e.reset()[0]
                pending[i] = False
                continue
            ai = _index(a, i)
            o[i], r[i], te[i], tr[i], _ = e.step(ai)
            pending[i] = bool(te[i] or tr[i])
        out.append((o, r, te, tr))
    return obs, out


def _index(batched, i):
    if isinstance(batched, tuple):
        return tuple(np.asarray(x)[i] for x in batched)
    return np.asarray(batched)[i]


@pytest.mark.parametrize(
    "task,action_space,threads,opts",
    [
        ("empty-goal", "parameterized", 1, {}),
        ("against-keeper", "flat-unit", 2, {}),
        ("2v2", "discrete", 1, {}),
        ("penalty", "flat", 3, {}),
        ("empty-goal", "flat-unit", 2, {"step_mode": "clean"}),
    ],
)
def test_next_step_vector_equals_loop_of_single_envs_bit_for_bit(task, action_space, threads, opts):
    """The next-step mode is the Rust VecEnv's Autoreset::NextStep (worker threads for
    threads > 1): bit for bit a Python loop of single envs, in both step modes."""
    n, steps, root = 5, 400, 1234
    venv = halffield.make_vec(task, n, action_space=action_space, threads=threads, **opts)
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert venv.threads == threads
    acts = _actions(venv.action_space, steps, 7)
    obs0, _ = venv.reset(seed=root)
    ref0, ref = _single_loop(task, n, root, acts, action_space, **opts)
    assert obs0.tobytes() == ref0.tobytes()
    episodes_ended = 0
    for a, (o, r, te, tr) in zip(acts, ref):
        vo, vr, vte, vtr, info = venv.step(a)
        assert vo.tobytes() == o.tobytes()
        assert vr.tobytes() == r.tobytes()
        assert (vte == te).all() and (vtr == tr).all()
        assert not (vte & vtr).any()
        episodes_ended += int((vte | vtr).sum())
    # The comparison must have crossed episode boundaries to test the autoreset.
    assert episodes_ended >= n


def test_same_step_autoreset_contract():
    """same-step (the Rust VecEnv): the ending step returns the next episode's first obs (what a
    single env's reset() returns) and the terminal one in final_obs."""
    n, steps, root = 4, 600, 99
    venv = halffield.make_vec("empty-goal", n, autoreset_mode="same-step", action_space="flat")
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    singles = [halffield.make("empty-goal", action_space="flat") for _ in range(n)]
    o, _ = venv.reset(seed=root)
    for i, e in enumerate(singles):
        assert e.reset(seed=halffield.child_seed(root, i))[0].tobytes() == o[i].tobytes()
    acts = _actions(venv.action_space, steps, 3)
    ends = 0
    for a in acts:
        vo, vr, vte, vtr, info = venv.step(a)
        for i, e in enumerate(singles):
            so, sr, ste, strn, _ = e.step(a[i])
            assert sr == vr[i] and ste == vte[i] and strn == vtr[i]
            if ste or strn:
                ends += 1
                assert info["_final_obs"][i]
                assert info["final_obs"][i].tobytes() == so.tobytes()
                so = e.reset()[0]
            assert vo[i].tobytes() == so.tobytes()
    assert ends >= n


def test_gymnasium_make_vec_vector_entry_point():
    venv = gym.make_vec("halffield/EmptyGoal-v0", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped if hasattr(venv, "unwrapped") else venv, halffield.HalffieldVectorEnv)
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, 59) and obs.dtype == np.float32
    assert venv.observation_space.contains(obs)
    obs, r, te, tr, info = venv.step(venv.action_space.sample())
    assert obs.shape == (3, 59) and r.dtype == np.float32 and te.dtype == bool
    assert info["status"].shape == (3,) and info["_status"].all()


def test_in_place_buffers_with_copy_false():
    venv = halffield.make_vec("empty-goal", 2, copy=False)
    o1, _ = venv.reset(seed=1)
    o2, *_ = venv.step(venv.action_space.sample())
    assert o1 is o2  # the same buffer, filled in place by Rust


def test_vector_bad_arguments():
    with pytest.raises(halffield.HalffieldError, match="autoreset_mode"):
        halffield.make_vec("empty-goal", 2, autoreset_mode="sometimes")
    with pytest.raises(halffield.HalffieldError, match="num_envs"):
        halffield.make_vec("empty-goal", 0)
    with pytest.raises(halffield.HalffieldError, match="controlled agents"):
        halffield.make_vec("2v2", 2, offense_agents=2, offense_npcs=0)
    venv = halffield.make_vec("empty-goal", 2)
    venv.reset(seed=0)
    with pytest.raises(halffield.HalffieldError, match="out of range"):
        venv.step((np.array([0, 7]), np.zeros((2, 2)), np.zeros((2, 1)), np.zeros((2, 2))))
    with pytest.raises(halffield.HalffieldError, match="seed"):
        venv.reset(seed=[1, 2])


@pytest.mark.parametrize("mode", ["next-step", "same-step"])
def test_results_do_not_depend_on_the_thread_count(mode):
    def run(threads):
        venv = halffield.make_vec("2v1", 6, action_space="flat", autoreset_mode=mode, threads=threads)
        acts = _actions(venv.action_space, 300, 5)
        out = [venv.reset(seed=8)[0].tobytes()]
        for a in acts:
            o, r, te, tr, _ = venv.step(a)
            out.append(o.tobytes() + r.tobytes() + te.tobytes() + tr.tobytes())
        return venv.threads, out

    t1, one = run(1)
    t2, two = run(2)
    assert (t1, t2) == (1, 2)
    assert one == two
