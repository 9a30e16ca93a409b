"""The examples run: pycma over the vector env improves the return; the Ray sweep runs its
tasks on a local Ray instance and collects a table."""

import csv
import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pycma_training_improves_the_return():
    pytest.importorskip("cma")
    example = load("pycma_train")
    result = example.train(generations=6, popsize=8, episodes=4, sigma=0.1, seed=2, eval_episodes=32, verbose=False)
    assert len(result["history"]) == 6
    assert result["final_return"] > result["initial_return"]
    # The weights are a ftnav policy.
    import ftnav

    policy = ftnav.policy_from_weights("simple", result["weights"])
    assert policy.architecture == "simple"


def test_pycma_forward_matches_the_simple_policy():
    """The example's numpy network is the simple policy: same actions on real observations."""
    import gymnasium
    import numpy as np

    import ftnav

    example = load("pycma_train")
    policy = ftnav.load_policy("simple")
    w = np.array(policy.weights)[None, :]
    env = gymnasium.make("ftnav/Maze-v0")
    obs, _ = env.reset(seed=3)
    for _ in range(20):
        y = example.forward(example.unpack(w), obs[None, None, :])[0, 0]
        want = policy.command(obs)
        got = tuple(int(v) for v in np.round(np.clip(50 * y, -50, 50)))
        assert got == want
        obs, _, term, trunc, _ = env.step(policy.act(obs))
        if term or trunc:
            break


def test_ray_sweep_on_a_local_instance(tmp_path):
    ray = pytest.importorskip("ray")
    example = load("ray_sweep")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, runtime_env=example.local_runtime_env())
    try:
        rows = example.main(
            [
                "--seeds", "1,2",
                "--fault-sets", "none;front,left",
                "--eval-faults", "none,front",
                "--eval-episodes", "10",
                "--generations", "2",
                "--population", "4",
                "--episodes-per-candidate", "2",
                "--validation-episodes", "8",
                "--hall-of-fame", "4",
                "--out", str(tmp_path),
            ]
        )
    finally:
        ray.shutdown()
    assert [(r["seed"], r["train_faults"]) for r in rows] == [(1, "none"), (1, "front,left"), (2, "none"), (2, "front,left")]
    with open(tmp_path / "sweep.csv") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 4 and "survival[front]" in table[0]
    assert all(0.0 <= float(r["survival[none]"]) <= 1.0 for r in table)
    assert len(list((tmp_path / "policies").glob("*.json"))) == 4
    assert (tmp_path / "seed1-none" / "checkpoint.json").is_file()


def test_the_examples_pass_mypy_strict_against_the_stubs(tmp_path):
    """The package's type stubs (ftnav/_ftnav.pyi, py.typed) type the examples."""
    pytest.importorskip("mypy")
    import subprocess
    import sys

    files = [str(EXAMPLES / "pycma_train.py"), str(EXAMPLES / "ray_sweep.py")]
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / "mypy"), *files],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert r.returncode == 0, r.stdout + r.stderr
