"""Python and the `ftnav` command line agree: trajectories, results.json, training."""

import json
import subprocess

import numpy as np
import pytest

import ftnav


def rust_round4(v):
    """Rounding to 0.1 mm / 0.1 mrad as `ftnav eval` writes poses (half away from zero)."""
    v = np.asarray(v) * 1e4
    return np.sign(v) * np.floor(np.abs(v) + 0.5) / 1e4


def run_eval(ftnav_bin, out, *args):
    subprocess.run([ftnav_bin, "eval", "--quiet", "--threads", "1", "--out", str(out), *args], check=True)
    return json.loads((out / "results.json").read_text()), json.loads((out / "trajectories.json").read_text())


def test_same_seed_same_trajectory_as_ftnav_eval(ftnav_bin, tmp_path):
    results, groups = run_eval(
        ftnav_bin, tmp_path, "--policy", "simple", "--faults", "front",
        "--episodes", "3", "--seed", "77", "--maze-seed", "2019",
    )
    trajectories = groups[0]["trajectories"]
    assert len(trajectories) == 3
    policy = ftnav.load_policy("simple")
    env = ftnav.MazeEnv(fault="front", maze_seed=2019)
    returns = []
    for t in trajectories:
        obs, info = env.reset(seed=ftnav.derive_seed(77, [2019, t["index"]]))
        policy.reset()
        poses, ret = [info["pose"]], 0.0
        while True:
            obs, r, term, trunc, info = env.step(policy.act(obs))
            ret += r
            poses.append(info["pose"])
            if term or trunc:
                break
        assert np.array_equal(rust_round4(poses), np.array(t["readings_at"]))
        assert term == t["collided"]
        returns.append(ret)
    entry = results["results"][0]
    assert abs(entry["mean_return"] - sum(returns) / len(returns)) < 1e-9


def test_evaluate_returns_the_data_of_results_json(ftnav_bin, tmp_path):
    cli, _ = run_eval(
        ftnav_bin, tmp_path, "--policy", "simple,braitenberg", "--faults", "none,dropout:right=0.3",
        "--episodes", "6", "--seed", "5", "--held-out", "1",
    )
    py = ftnav.evaluate(["simple", "braitenberg"], faults="none,dropout:right=0.3", episodes=6, seed=5, held_out=1, threads=2)
    assert set(py) == set(cli)
    for key in ("ftnav_version", "seeds", "config", "results", "held_out_results"):
        assert py[key] == cli[key], key
    assert len(py["results"]) == 4 and py["results"][1]["fault"] == "dropout:right=0.3"


def test_train_matches_ftnav_train(ftnav_bin, tmp_path):
    settings = dict(generations=2, fine_tune=1, population=4, episodes_per_candidate=2, restarts=0)
    seen = []
    policy = ftnav.train("simple", out=tmp_path / "py", seed=3, threads=2, on_generation=seen.append, **settings)
    assert [r["generation"] for r in seen] == [1, 2, 3]
    for name in ("checkpoint.json", "training.csv", "policy.json"):
        assert (tmp_path / "py" / name).is_file()
    subprocess.run(
        [ftnav_bin, "train", "--quiet", "--threads", "1", "--policy", "simple", "--seed", "3",
         "--generations", "2", "--fine-tune", "1", "--population", "4",
         "--episodes-per-candidate", "2", "--restarts", "0", "--out", str(tmp_path / "cli")],
        check=True,
    )
    cli = json.loads((tmp_path / "cli" / "policy.json").read_text())
    assert policy.weights == cli["weights"]
    assert ftnav.load_policy(tmp_path / "py" / "policy.json").weights == policy.weights
    # The finished checkpoint is taken up again: no more training, the same policy.
    again = ftnav.train("simple", out=tmp_path / "py", seed=3, on_generation=seen.append, **settings)
    assert again.weights == policy.weights and len(seen) == 3


def test_the_wheel_installs_the_ftnav_command(tmp_path):
    """`ftnav` on the PATH of the environment the package is installed in is the CLI, run
    in-process by the native module (the same code as the Rust binary)."""
    import shutil
    import sys
    from pathlib import Path

    exe = shutil.which("ftnav", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("the package is not installed with its scripts (pip install ./python)")
    help_ = subprocess.run([exe, "--help"], capture_output=True, text=True, check=True)
    assert "eval" in help_.stdout and "train" in help_.stdout
    out = tmp_path / "eval"
    subprocess.run([exe, "eval", "--policy", "simple", "--faults", "none", "--episodes", "5", "--out", str(out)], check=True)
    results = json.loads((out / "results.json").read_text())
    py = ftnav.evaluate("simple", faults="none", episodes=5)
    assert results["results"] == py["results"]
    bad = subprocess.run([exe, "eval", "--episodes", "nope"], capture_output=True, text=True)
    assert bad.returncode == 2 and "episodes" in bad.stderr


def test_python_dash_m_ftnav_and_main(tmp_path):
    import sys

    # `-m` puts the working folder first on sys.path: run it outside python/.
    r = subprocess.run([sys.executable, "-m", "ftnav", "--version"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0 and "ftnav" in r.stdout
    from ftnav.cli import main

    assert main(["--help"]) == 0
    assert main(["eval", "--no-such-flag"]) == 2


@pytest.mark.parametrize("name", ["simple", "fault-tolerant", "paper-simple", "paper-fault-tolerant", "braitenberg", "reactive"])
def test_evaluate_equals_ftnav_eval_for_every_shipped_policy(ftnav_bin, tmp_path, name):
    cli, _ = run_eval(ftnav_bin, tmp_path, "--policy", name, "--faults", "none,front", "--episodes", "4", "--seed", "9")
    py = ftnav.evaluate(name, faults="none,front", episodes=4, seed=9)
    for key in ("ftnav_version", "seeds", "config", "results", "held_out_results"):
        assert py[key] == cli[key], key
