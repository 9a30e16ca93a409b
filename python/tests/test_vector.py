"""The batched vector env: make_vec, Gymnasium's next-step autoreset, equality with the
single environments, determinism across thread counts."""

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import ftnav


def test_make_vec_uses_the_rust_vector_env():
    envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=4)
    assert isinstance(envs.unwrapped, ftnav.MazeVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = envs.reset(seed=0)
    assert obs.shape == (4, 8) and envs.observation_space.contains(obs)
    obs, r, term, trunc, info = envs.step(envs.action_space.sample())
    assert r.shape == (4,) and term.dtype == np.bool_ and info["pose"].shape == (4, 3)
    fa = gymnasium.make_vec("ftnav/MazeFaultAware-v0", num_envs=3, fault=["none", "front", "left"])
    obs, info = fa.reset(seed=0)
    assert obs.shape == (3, 13)
    assert obs[:, :3].tolist() == [[1, 1, 1], [1, 0, 1], [1, 1, 0]]


def run_singles(n, seed, actions, **kwargs):
    """N single environments driven with Gymnasium's next-step autoreset by hand."""
    envs = [ftnav.MazeEnv(**kwargs) for _ in range(n)]
    obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]
    done = [False] * n
    rows = []
    for a in actions:
        step = []
        for i, e in enumerate(envs):
            if done[i]:
                o, _ = e.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, _ = e.step(a[i])
            done[i] = te or tr
            step.append((o, r, te, tr))
        rows.append(step)
    return obs, rows


@pytest.mark.parametrize("num_threads", [1, 2])
def test_vector_equals_single_envs_with_next_step_autoreset(num_threads):
    n, seed = 5, 40
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(80, n, 2))
    obs0, rows = run_singles(n, seed, actions, fault="dropout:right=0.3")
    envs = ftnav.MazeVectorEnv(num_envs=n, fault="dropout:right=0.3", num_threads=num_threads)
    obs, _ = envs.reset(seed=seed)
    assert np.array_equal(obs, np.array(obs0))
    resets = 0
    for a, step in zip(actions, rows):
        obs, r, te, tr, _ = envs.step(a)
        assert np.array_equal(obs, np.array([s[0] for s in step]))
        assert np.array_equal(r, np.array([s[1] for s in step]))
        assert te.tolist() == [s[2] for s in step]
        assert tr.tolist() == [s[3] for s in step]
        resets += int(np.sum(te | tr))
    assert resets > n  # random actions end many episodes: autoreset was exercised


def test_thread_counts_give_identical_batches():
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, size=(40, 64, 2))
    outs = []
    for threads in (1, 2, 3):
        envs = ftnav.MazeVectorEnv(num_envs=64, num_threads=threads)
        obs, _ = envs.reset(seed=9)
        trace = [obs]
        for a in actions:
            o, r, te, tr, info = envs.step(a)
            trace += [o, r, te, tr, info["pose"]]
        outs.append(trace)
    for other in outs[1:]:
        assert all(np.array_equal(x, y) for x, y in zip(outs[0], other))


def test_unseeded_reset_is_random_and_seed_lists_work():
    envs = ftnav.MazeVectorEnv(num_envs=2)
    a, _ = envs.reset()
    b, _ = ftnav.MazeVectorEnv(num_envs=2).reset()
    assert not np.array_equal(a, b)
    c, _ = envs.reset(seed=[5, 5])
    assert np.array_equal(c[0], c[1])
