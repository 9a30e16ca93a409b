"""The single environments: registration, check_env, seeds, spaces, info, rendering."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ftnav

IDS = ["ftnav/Maze-v0", "ftnav/MazeFaultAware-v0"]


def test_make_after_import():
    env = gymnasium.make("ftnav/Maze-v0")
    obs, info = env.reset(seed=0)
    assert obs.shape == (8,)
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    env = gymnasium.make(env_id, render_mode="rgb_array").unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_trajectory_other_seed_other(env_id):
    def run(seed):
        env = gymnasium.make(env_id)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(5)
        out = [obs]
        for _ in range(30):
            obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 2))
            out.append(np.concatenate([obs, [r], info["pose"]]))
            if term or trunc:
                break
        return out

    a, b, c = run(7), run(7), run(8)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], c[0])


def test_unseeded_resets_continue_the_seed_sequence():
    env = ftnav.MazeEnv()
    env.reset(seed=3)
    assert env.episode_seed == 3
    env.reset()
    assert env.episode_seed == ftnav.derive_seed(3, [1])


def test_observation_layouts_and_info():
    env = gymnasium.make("ftnav/MazeFaultAware-v0", fault="front", xi="oracle")
    obs, info = env.reset(seed=1)
    assert obs.shape == (13,)
    assert list(obs[:3]) == [1.0, 0.0, 1.0]  # ξ: the front sensor is dead
    assert obs[4] == 1.0  # a dead sensor reads its maximum range
    assert abs(obs[9] ** 2 + obs[10] ** 2 - 1) < 1e-12  # sin, cos of the compass
    assert list(info["working"]) == [True, False, True]
    for key in ("pose", "distance", "coverage_cells", "working"):
        assert key in info
    obs, r, term, trunc, info = env.step(np.array([1.0, 1.0]))
    assert info["step"] == 1 and info["distance"] > 0


def test_reward_is_the_simulators_and_episode_ends():
    """Full speed ahead: the reward is rf × Σλ (integer cells) until the collision, which
    terminates with reward 0; a gentle spin in place survives to truncation."""
    env = gymnasium.make("ftnav/Maze-v0")
    env.reset(seed=11)
    rewards = []
    for _ in range(60):
        _, r, term, trunc, info = env.step([1.0, 1.0])
        rewards.append(r)
        if term or trunc:
            break
    assert term and not trunc and rewards[-1] == 0.0
    assert all(float(r).is_integer() and r >= 1 for r in rewards[:-1])
    env.reset(seed=11)
    steps = 0
    while True:
        _, r, term, trunc, _ = env.step([-0.04, 0.04])
        steps += 1
        assert r == 0.0  # turning in place is not driving forwards: rf = 0
        if term or trunc:
            break
    assert trunc and not term and steps == 60


def test_fixed_maze_and_world_kinds(tmp_path):
    env = ftnav.MazeEnv(maze_seed=2019, render_mode="rgb_array")
    env.reset(seed=1)
    walls1 = env._sim.render_data()["walls"]
    env.reset(seed=2)
    assert env._sim.render_data()["walls"] == walls1
    arena = ftnav.MazeEnv(world="arena")
    _, info = arena.reset(seed=0)
    assert np.allclose(info["pose"][:2], [0.8, 0.4])
    cfg = tmp_path / "sim.toml"
    cfg.write_text("[episode]\nmax_steps = 5\n")
    for config in (str(cfg), cfg, {"episode": {"max_steps": 5}}):
        env = ftnav.MazeEnv(config=config)
        env.reset(seed=0)
        n = 0
        while True:
            _, _, term, trunc, _ = env.step([0.02, -0.02])
            n += 1
            if term or trunc:
                break
        assert n == 5 and trunc


def test_reset_options_change_fault_and_maze():
    env = ftnav.MazeEnv()
    _, info = env.reset(seed=0, options={"fault": "left+front", "maze_seed": 2019})
    assert list(info["true_working"]) == [True, False, False]


def test_render_shows_maze_robot_cones_and_trail():
    env = gymnasium.make("ftnav/Maze-v0", render_mode="rgb_array")
    env.reset(seed=4)
    for _ in range(3):
        env.step([0.6, 0.5])
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    colours = {tuple(c) for c in img.reshape(-1, 3)[:: 7]}
    from ftnav import render as R

    assert R._WALL in colours and R._ROBOT in colours and R._TRAIL in colours
    assert any(c[1] > c[0] + 20 for c in colours)  # greenish cone pixels


@pytest.mark.parametrize("env_id", [i for i in gymnasium.registry if i.startswith("ftnav/")])
def test_every_registered_id_has_its_episode_length_and_passes_check_env(env_id):
    assert gymnasium.spec(env_id).max_episode_steps == 60
    env = gymnasium.make(env_id)
    assert env.spec.max_episode_steps == 60
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []


def episode_length(env, seed=11):
    env.reset(seed=seed)
    n = 0
    while True:
        _, _, term, trunc, _ = env.step([-0.04, 0.04])  # turns in place: survives
        n += 1
        if term or trunc:
            return n, trunc


def test_max_episode_steps_is_honoured_or_refused():
    assert episode_length(gymnasium.make("ftnav/Maze-v0")) == (60, True)
    assert episode_length(gymnasium.make("ftnav/Maze-v0", max_episode_steps=25)) == (25, True)
    with pytest.raises(ValueError, match="^max_episode_steps: 100 is more than .*max_steps"):
        gymnasium.make("ftnav/Maze-v0", max_episode_steps=100).reset(seed=0)
    longer = {"episode": {"max_steps": 100}}
    with pytest.raises(ValueError, match="^max_episode_steps: .*pass max_episode_steps=100"):
        gymnasium.make("ftnav/Maze-v0", config=longer).reset(seed=0)
    assert episode_length(gymnasium.make("ftnav/Maze-v0", config=longer, max_episode_steps=100)) == (100, True)
    assert episode_length(ftnav.MazeEnv(config=longer)) == (100, True)


def test_vector_episode_length():
    def length(envs):
        envs.reset(seed=11)
        for n in range(1, 200):
            _, _, term, trunc, _ = envs.step(np.tile([-0.04, 0.04], (2, 1)))
            if trunc.all():
                return n
        return None

    assert length(gymnasium.make_vec("ftnav/Maze-v0", num_envs=2)) == 60
    assert length(gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, max_episode_steps=20)) == 20
    with pytest.raises(ValueError, match="^max_episode_steps: "):
        gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, max_episode_steps=100)
    longer = {"episode": {"max_steps": 90}}
    assert length(gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, config=longer, max_episode_steps=90)) == 90


def test_the_wheel_trim_in_a_dict_config_straightens_a_weak_motor():
    """``config={"robot": {"wheel_trim": {"enabled": ...}}}`` reaches the simulator: with the
    left motor at half strength the encoders of a straight command (0.4 → 20 units each)
    show the left wheel at half the right's speed open loop, and at about the right's once
    the trim has learnt the motors (the observation's last two values). Unset, the trim
    runs with the detector (``xi="detected"``, the default) and not under ``xi="oracle"``."""

    def wheel_ratio(config, xi="detected"):
        env = ftnav.MazeEnv(fault="motor:left=0.5", maze_seed=2019, config=config, xi=xi)
        env.reset(seed=3)
        for _ in range(6):
            obs, _, terminated, truncated, _ = env.step(np.array([0.4, 0.4]))
            assert not (terminated or truncated)
        env.close()
        return obs[6] / obs[7]

    assert wheel_ratio({"robot": {"wheel_trim": {"enabled": False}}}) == pytest.approx(0.5, abs=0.06)
    assert wheel_ratio(None, xi="oracle") == pytest.approx(0.5, abs=0.06)
    assert wheel_ratio(None) == pytest.approx(1.0, abs=0.06)
    on = {"robot": {"wheel_trim": {"enabled": True}}}
    assert wheel_ratio(on, xi="oracle") == pytest.approx(1.0, abs=0.06)
