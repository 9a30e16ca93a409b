"""Pickling: environments, vector envs and policies round-trip through pickle,
cloudpickle and copy.deepcopy, and the copies continue bit for bit."""

import copy
import pickle

import numpy as np
import pytest

import ftnav
from conftest import ray_runtime_env

cloudpickle = pytest.importorskip("cloudpickle")

ROUND_TRIPS = {
    "pickle": lambda x: pickle.loads(pickle.dumps(x)),
    "cloudpickle": lambda x: cloudpickle.loads(cloudpickle.dumps(x)),
    "deepcopy": copy.deepcopy,
}

ENVS = {
    "simple": dict(),
    "fault-aware, dropout": dict(observation="fault-aware", fault="dropout:right=0.3"),
    "sampled faults, fixed maze": dict(faults="all", maze_seed=2019),
    "fault-tolerant step": dict(observation="fault-aware", step="fault-tolerant", fault="front"),
    "rendering": dict(render_mode="rgb_array"),
}


def drive(env, rng, steps):
    """`steps` random steps with resets after each episode end; observations and rewards."""
    out = []
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out += [obs, r, info["pose"], info["fault"]]
        if term or trunc:
            obs, info = env.reset()
            out += [obs, info["pose"]]
    return out


@pytest.mark.parametrize("how", sorted(ROUND_TRIPS))
@pytest.mark.parametrize("kind", sorted(ENVS))
def test_env_round_trip_continues_bit_identically(kind, how):
    env = ftnav.MazeEnv(**ENVS[kind])
    env.reset(seed=5)
    drive(env, np.random.default_rng(0), 7)
    copy_ = ROUND_TRIPS[how](env)
    a = drive(env, np.random.default_rng(1), 100)
    b = drive(copy_, np.random.default_rng(1), 100)
    assert len(a) == len(b) > 200
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    if kind == "rendering":
        assert np.array_equal(env.render(), copy_.render())


def test_env_pickles_before_reset_and_keeps_its_seed_sequence():
    env = ftnav.MazeEnv()
    fresh = pickle.loads(pickle.dumps(env))
    obs_a, _ = env.reset(seed=3)
    obs_b, _ = fresh.reset(seed=3)
    assert np.array_equal(obs_a, obs_b)
    env.reset()
    again = pickle.loads(pickle.dumps(env))
    assert again.episode_seed == env.episode_seed == ftnav.derive_seed(3, [1])
    env.reset()
    again.reset()
    assert again.episode_seed == env.episode_seed == ftnav.derive_seed(3, [2])


def vector_trace(envs, rng, steps, policy=False):
    out = []
    for _ in range(steps):
        a = None if policy else rng.uniform(-1, 1, envs.action_space.shape)
        obs, r, term, trunc, info = envs.step(a)
        out += [obs, r, term, trunc, info["pose"], info["fault"]]
    return out


@pytest.mark.parametrize("how", sorted(ROUND_TRIPS))
@pytest.mark.parametrize(
    "kwargs",
    [
        dict(fault=["none", "front", "left", "dropout:right=0.3"]),
        dict(faults={"none": 1, "front+left": 2}, num_threads=2),
        dict(observation="fault-aware", step="fault-tolerant"),
        dict(policy="simple"),
        dict(policy="fault-tolerant", observation="fault-aware"),
        dict(autoreset_mode="same_step"),
    ],
    ids=["fixed faults", "sampled, 2 threads", "fault-tolerant step", "simple policy", "fault-tolerant policy", "same-step autoreset"],
)
def test_vector_env_round_trip_continues_bit_identically(kwargs, how):
    envs = ftnav.MazeVectorEnv(num_envs=4, **kwargs)
    policy = "policy" in kwargs
    envs.reset(seed=11)
    vector_trace(envs, np.random.default_rng(0), 9, policy)
    copy_ = ROUND_TRIPS[how](envs)
    a = vector_trace(envs, np.random.default_rng(1), 100, policy)
    b = vector_trace(copy_, np.random.default_rng(1), 100, policy)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    assert sum(int(np.sum(t)) for t in a[2::6]) + sum(int(np.sum(t)) for t in a[3::6]) > 0  # episodes ended


@pytest.mark.parametrize("how", sorted(ROUND_TRIPS))
@pytest.mark.parametrize("name", ["simple", "paper-simple", "braitenberg", "reactive", "from weights"])
def test_policy_round_trip(name, how):
    if name == "from weights":
        p = ftnav.policy_from_weights("simple", ftnav.load_policy("simple").weights)
    else:
        p = ftnav.load_policy(name)
    q = ROUND_TRIPS[how](p)
    assert q.name == p.name and q.weights == p.weights and repr(q) == repr(p)
    obs = np.random.default_rng(2).uniform(0, 1, (50, 8))
    assert np.array_equal(p.act(obs), q.act(obs))


@pytest.mark.parametrize("how", sorted(ROUND_TRIPS))
def test_fault_tolerant_policy_keeps_its_fused_state(how):
    env = ftnav.MazeEnv(observation="fault-aware", step="fault-tolerant", fault="left")
    p = ftnav.load_policy("fault-tolerant")
    obs, _ = env.reset(seed=1, options={"perception": p.perception()})
    for _ in range(3):
        obs, *_ = env.step(p.act(obs))
    q = ROUND_TRIPS[how](p)
    e2 = ROUND_TRIPS[how](env)
    for _ in range(20):
        a, b = p.act(obs), q.act(obs)
        assert a == b
        obs, _, term, trunc, _ = env.step(a)
        obs2, *_ = e2.step(b)
        assert np.array_equal(obs, obs2)
        if term or trunc:
            break


def test_a_policy_is_sent_to_a_ray_worker(tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, runtime_env=ray_runtime_env(tmp_path))
    try:

        @ray.remote
        def act(policy, obs):
            return policy.name, policy.act(obs)

        p = ftnav.load_policy("simple")
        obs = np.random.default_rng(3).uniform(0, 1, (16, 8))
        name, actions = ray.get(act.remote(p, obs))
        assert name == "simple" and np.array_equal(actions, p.act(obs))
    finally:
        ray.shutdown()
