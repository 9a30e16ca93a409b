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
    fa = gymnasium.make_vec(
        "ftnav/MazeFaultAware-v0", num_envs=3, fault=["none", "front", "left"], xi="oracle"
    )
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


@pytest.mark.parametrize("num_threads", [1, 2])
def test_same_step_autoreset_equals_single_envs(num_threads):
    """Same-step mode: the step that ends an episode returns the next episode's first
    observation, the ending step's reward and flags, and the last observation in
    info["final_obs"], as SyncVectorEnv in AutoresetMode.SAME_STEP over single envs."""
    from gymnasium.vector import SyncVectorEnv

    n, seed = 5, 40
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(80, n, 2))
    ours = ftnav.MazeVectorEnv(num_envs=n, fault="front", num_threads=num_threads, autoreset_mode=AutoresetMode.SAME_STEP)
    ref = SyncVectorEnv([lambda: ftnav.MazeEnv(fault="front") for _ in range(n)], autoreset_mode=AutoresetMode.SAME_STEP)
    a, _ = ours.reset(seed=seed)
    b, _ = ref.reset(seed=seed)
    assert np.array_equal(a, b)
    ends = 0
    for act in actions:
        o1, r1, te1, tr1, i1 = ours.step(act)
        o2, r2, te2, tr2, i2 = ref.step(act)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
        assert np.array_equal(te1, te2) and np.array_equal(tr1, tr2)
        done = te1 | tr1
        assert np.array_equal(i1.get("_final_obs", np.zeros(n, bool)), done)
        for k in np.flatnonzero(done):
            assert np.array_equal(i1["final_obs"][k], i2["final_obs"][k])
            assert np.array_equal(i1["final_info"]["pose"][k], i2["final_info"]["pose"][k])
        ends += int(done.sum())
    assert ends > n


def _snapshot(value):
    """A deep copy of a step's arrays and info (nested dicts of arrays)."""
    if isinstance(value, dict):
        return {k: _snapshot(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return tuple(_snapshot(v) for v in value)
    return np.array(value, copy=True)


def _same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, tuple):
        return all(_same(x, y) for x, y in zip(a, b))
    return a.dtype == b.dtype and np.array_equal(a, b)


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_returned_arrays_are_not_overwritten_by_later_steps(mode):
    """Every step returns new arrays (Gymnasium's copy semantics): what a step returned
    is left as it was by the following steps and resets."""
    envs = ftnav.MazeVectorEnv(num_envs=6, num_threads=1, autoreset_mode=mode, faults="all")
    envs.action_space.seed(0)
    kept = [envs.reset(seed=2)]
    copies = [_snapshot(kept[0])]
    for _ in range(40):
        out = envs.step(envs.action_space.sample())
        kept.append(out)
        copies.append(_snapshot(out))
    kept.append(envs.reset(seed=3))
    copies.append(_snapshot(kept[-1]))
    envs.step(envs.action_space.sample())
    assert all(_same(k, c) for k, c in zip(kept, copies))
    # Distinct steps do not share memory.
    assert not np.shares_memory(kept[1][0], kept[2][0])
    assert not np.shares_memory(kept[1][4]["pose"], kept[2][4]["pose"])


def _trace(envs, steps, policy=False, seed=11):
    envs.action_space.seed(seed)
    out = [_snapshot(envs.reset(seed=seed))]
    for _ in range(steps):
        out.append(_snapshot(envs.step(None if policy else envs.action_space.sample())))
    return out


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(policy="simple"),
        dict(faults="all", observation="fault-aware", autoreset_mode="same_step"),
        dict(observation="fault-aware", step="fault-tolerant", fault="front"),
    ],
)
def test_thread_counts_give_identical_batches_with_policies_faults_and_steps(kwargs):
    """Bit-identical batches (observations, rewards, flags, every info array, the ended
    episodes' final observations) for 1, 2 and 4 threads, and from run to run."""
    policy = "policy" in kwargs
    traces = [
        _trace(ftnav.MazeVectorEnv(num_envs=37, num_threads=t, **kwargs), 30, policy) for t in (1, 2, 4, 2)
    ]
    for other in traces[1:]:
        assert all(_same(a, b) for a, b in zip(traces[0], other))


@pytest.mark.parametrize("step,observation", [("wheels", "simple"), ("fault-tolerant", "fault-aware")])
def test_action_space_samples_what_a_batched_box_samples(step, observation):
    """The vector env's action space equals gymnasium's batch_space of the single one and
    its faster sample() draws the same values from the same seed."""
    from gymnasium.vector.utils import batch_space

    envs = ftnav.MazeVectorEnv(num_envs=5, observation=observation, step=step)
    ref = batch_space(envs.single_action_space, 5)
    assert envs.action_space == ref
    envs.action_space.seed(7)
    ref.seed(7)
    for _ in range(5):
        a, b = envs.action_space.sample(), ref.sample()
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
        assert envs.action_space.contains(a)


def test_benchmark_prints_the_vector_env_beside_the_simulator(tmp_path):
    """The benchmark measures the vector env and the simulator's own batched stepping of
    the same workload in one run and prints them side by side (tiny settings)."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "benchmarks" / "vector_throughput.py"
    out = tmp_path / "bench.json"
    args = ["--repeats", "1", "--seconds", "0.02", "--sizes", "1,4", "--sync-sizes", "4", "--json", str(out)]
    text = subprocess.run([sys.executable, str(script), *args], cwd=tmp_path, check=True, capture_output=True, text=True).stdout
    rows = {r["row"]: r for r in json.loads(out.read_text())["rows"]}
    for row in ("rust reference (policy steps)", "rust random, N=4", "make_vec, N=4", "sync, N=4"):
        assert row in rows and rows[row]["steps_per_cpu_s"] > 0
        assert f"| {row} |" in text
    assert "make_vec / rust random, N=4" in text and "parallel efficiency" in text
