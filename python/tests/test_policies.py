"""Policies on batches, inside the vector env, and the fault-tolerant policies acting in
Python through the fault-tolerant step: the same numbers as the evaluation protocol."""

import gymnasium
import numpy as np
import pytest

import ftnav

SHIPPED = ["simple", "fault-tolerant", "paper-simple", "paper-fault-tolerant"]
FAULT_TOLERANT = ["fault-tolerant", "paper-fault-tolerant"]


@pytest.mark.parametrize("name", ["simple", "paper-simple", "braitenberg", "reactive"])
@pytest.mark.parametrize("dim", [8, 13])
def test_batch_act_equals_row_by_row(name, dim):
    p = ftnav.load_policy(name)
    rng = np.random.default_rng(4)
    obs = rng.uniform(0, 1, (64, dim))
    if dim == 13:
        obs[:, :3] = rng.integers(0, 2, (64, 3))
    out = p.act(obs)
    assert isinstance(out, np.ndarray) and out.shape == (64, 2) and out.dtype == np.float64
    assert np.array_equal(out, np.array([p.act(row) for row in obs]))
    assert p.act(np.zeros((0, dim))).shape == (0, 2)


def run_fault_tolerant_episodes(name, fault, seed, episodes):
    """The shipped fault-tolerant policy in Python over the fault-tolerant step, seeded as
    ftnav eval's test maze."""
    env = gymnasium.make("ftnav/MazeFaultAware-v0", step="fault-tolerant", fault=fault, maze_seed=2019)
    p = ftnav.load_policy(name)
    returns, survived = [], []
    for i in range(episodes):
        p.reset()
        obs, _ = env.reset(seed=ftnav.derive_seed(seed, [2019, i]), options={"perception": p.perception()})
        ret = 0.0
        while True:
            obs, r, term, trunc, info = env.step(p.act(obs))
            ret += r
            if term or trunc:
                break
        returns.append(ret)
        survived.append(not term)
    return returns, survived


@pytest.mark.parametrize("name", FAULT_TOLERANT)
@pytest.mark.parametrize("fault", ["none", "front", "left+right"])
def test_fault_tolerant_policy_in_python_equals_evaluate(name, fault):
    returns, survived = run_fault_tolerant_episodes(name, fault, seed=7, episodes=6)
    result = ftnav.evaluate(name, faults=fault, episodes=6, seed=7)["results"][0]
    assert result["mean_return"] == pytest.approx(sum(returns) / 6, abs=1e-9)
    assert result["survival_rate"] == pytest.approx(sum(survived) / 6, abs=1e-12)


def test_a_users_fault_tolerant_controller_runs_in_the_fault_tolerant_step():
    env = gymnasium.make(
        "ftnav/MazeFaultAware-v0", step="fault-tolerant", fault="front", xi="oracle"
    )
    assert env.action_space.shape == (8,) and env.observation_space.shape == (39,)
    obs, info = env.reset(seed=0, options={"perception": [0.2, -0.2, 0.0, 0.0, -0.2, 0.2]})
    assert env.observation_space.contains(obs)
    assert list(obs[[0, 1, 2, 13, 14, 15]]) == [1, 0, 1, 1, 0, 1]  # ξ of each reading
    steps = 0
    while True:
        # Scan left and right, then creep forward: a hand-written fault-tolerant step.
        obs, r, term, trunc, info = env.step([0.1, 0.1, 0.2, -0.2, 0.0, 0.0, -0.2, 0.2])
        steps += 1
        assert info["step"] == steps
        if term or trunc:
            break
    assert steps <= 60


@pytest.mark.parametrize("name", SHIPPED + ["braitenberg", "reactive"])
def test_policy_inside_the_vector_env_equals_evaluate(name):
    """Env i's first episode is eval's episode i of the test maze."""
    n, seed = 6, 3
    obs_kind = "fault-aware" if name in FAULT_TOLERANT else "simple"
    envs = ftnav.MazeVectorEnv(num_envs=n, policy=name, maze_seed=2019, observation=obs_kind, num_threads=2)
    envs.reset(seed=[ftnav.derive_seed(seed, [2019, i]) for i in range(n)])
    ret, done, survived = np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)
    while not done.all():
        _, r, term, trunc, _ = envs.step(None)
        ret += np.where(done, 0.0, r)
        survived |= ~done & trunc
        done |= term | trunc
    result = ftnav.evaluate(name, episodes=n, seed=seed)["results"][0]
    assert result["mean_return"] == pytest.approx(ret.mean(), abs=1e-9)
    assert result["survival_rate"] == pytest.approx(survived.mean(), abs=1e-12)


def test_make_vec_with_a_policy_object():
    p = ftnav.load_policy("simple")
    envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=3, policy=p)
    envs.reset(seed=0)
    obs, r, term, trunc, info = envs.step(None)
    assert obs.shape == (3, 8) and r.shape == (3,)
    with pytest.raises(ValueError, match="^actions: "):
        envs.step(np.zeros((3, 2)))


def test_check_env_passes_on_the_fault_tolerant_step():
    import warnings

    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("ftnav/MazeFaultAware-v0", step="fault-tolerant", faults="all")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []


def test_fault_tolerant_step_in_the_vector_env_with_autoresets_equals_single_envs():
    """The shipped fault-tolerant policy on a batch of fault-tolerant steps: reset's
    perception moves per env, and at an autoreset the action's perception moves, give
    the episodes of single environments (two episodes per env)."""
    n, base, fault = 4, 50, "left"
    p = ftnav.load_policy("fault-tolerant")
    envs = ftnav.MazeVectorEnv(num_envs=n, observation="fault-aware", step="fault-tolerant", fault=fault)
    obs, _ = envs.reset(seed=base, options={"perception": p.perception(rows=n)})
    returns = [[0.0] for _ in range(n)]
    ended = np.zeros(n, bool)
    episodes = np.zeros(n, int)
    while (episodes < 2).any():
        a = p.act(obs)
        if ended.any():
            rows = np.flatnonzero(ended).tolist()
            p.reset(rows=rows)
            a[rows, 2:] = p.perception(rows=n)[rows]
        obs, r, term, trunc, _ = envs.step(a)
        for i in range(n):
            if not ended[i] and episodes[i] < 2:
                returns[i][-1] += r[i]
        episodes += ended
        for i in np.flatnonzero(ended & (episodes < 2)):
            returns[i].append(0.0)
        ended = term | trunc
    single = ftnav.MazeEnv(observation="fault-aware", step="fault-tolerant", fault=fault)
    for i in range(n):
        got = []
        for k in range(2):
            q = ftnav.load_policy("fault-tolerant")
            o, _ = single.reset(seed=base + i if k == 0 else None, options={"perception": q.perception()})
            ret = 0.0
            while True:
                o, r1, te, tr, _ = single.step(q.act(o))
                ret += r1
                if te or tr:
                    break
            got.append(ret)
        assert returns[i][:2] == pytest.approx(got, abs=1e-9)
