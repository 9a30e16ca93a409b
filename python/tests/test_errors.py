"""Bad arguments raise Python exceptions that name the argument."""

import gymnasium
import numpy as np
import pytest

import ftnav


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"fault": "frnt"}, "fault"),
        ({"fault": "dropout:right=7"}, "fault"),
        ({"config": "/no/such/file.toml"}, "config"),
        ({"config": {"episode": {"max_steps": 0}}}, "config"),
        ({"config": {"no_such_section": 1}}, "config"),
        ({"world": "moon"}, "world"),
        ({"world": "/no/such/map.toml"}, "world"),
        ({"observation": "pixels"}, "observation"),
        ({"maze_seed": -1}, "maze_seed"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_constructor_arguments(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        ftnav.MazeEnv(**kwargs)


def test_bad_arguments_through_make_and_make_vec():
    with pytest.raises(ValueError, match="^fault: unknown fault scenario `frnt`"):
        gymnasium.make("ftnav/Maze-v0", fault="frnt")
    with pytest.raises(ValueError, match="^fault: "):
        gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, fault="frnt")
    with pytest.raises(ValueError, match="^config: "):
        gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, config="/no/such.toml")


@pytest.mark.parametrize("action", [[1.0, 1.0, 1.0], [1.0], [[1.0, 1.0]], [np.nan, 0.0]])
def test_bad_actions(action):
    env = ftnav.MazeEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="^action: "):
        env.step(np.array(action))


def test_bad_vector_actions_and_options():
    env = ftnav.MazeVectorEnv(num_envs=3)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="^actions: "):
        env.step(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="^actions: "):
        env.step(np.full((3, 2), np.inf))
    with pytest.raises(ValueError, match="^options: "):
        env.reset(options={"falts": "front"})
    with pytest.raises(ValueError, match="^fault: "):
        ftnav.MazeVectorEnv(num_envs=3, fault=["none", "front"])
    with pytest.raises(ValueError, match="^num_envs: "):
        ftnav.MazeVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="^seed: "):
        env.reset(seed=[1, 2])


def test_bad_policy_evaluate_and_train_arguments(tmp_path):
    with pytest.raises(ValueError, match="^policy: unknown policy"):
        ftnav.load_policy("nope")
    with pytest.raises(ValueError, match="^policy: "):
        ftnav.load_policy(str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match="^weights: "):
        ftnav.policy_from_weights("simple", [0.0] * 3)
    with pytest.raises(ValueError, match="^obs: "):
        ftnav.load_policy("simple").act([0.0] * 5)
    with pytest.raises(ValueError, match="^obs: the fault-tolerant policy makes its own perception moves"):
        ftnav.load_policy("fault-tolerant").act([0.0] * 13)
    with pytest.raises(ValueError, match="^fault: "):
        ftnav.evaluate("simple", faults="frnt", episodes=1)
    with pytest.raises(ValueError, match="^policy: "):
        ftnav.evaluate("nope", episodes=1)
    with pytest.raises(ValueError, match="^config: "):
        ftnav.evaluate("simple", episodes=1, config="/no/such.toml")
    with pytest.raises(ValueError, match="^policy: "):
        ftnav.train("big", out=tmp_path / "t")
    with pytest.raises(ValueError, match="^preset: "):
        ftnav.train(out=tmp_path / "t", preset="fast")
    with pytest.raises(ValueError, match="^faults: "):
        ftnav.train(out=tmp_path / "t", faults=["frnt"])


def test_a_batch_too_large_to_allocate_is_an_error_naming_num_envs():
    with pytest.raises((MemoryError, ValueError), match="^num_envs: "):
        gymnasium.make_vec("ftnav/Maze-v0", num_envs=10**7)
    with pytest.raises((MemoryError, ValueError), match="^num_envs: "):
        ftnav.MazeVectorEnv(num_envs=2**62)


def test_step_before_reset_and_after_close():
    env = ftnav.MazeEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    env.reset(seed=0)
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.step([0.0, 0.0])
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()
    envs = ftnav.MazeVectorEnv(num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.zeros((2, 2)))
    envs.reset(seed=0)
    envs.close()
    with pytest.raises(RuntimeError, match="closed"):
        envs.step(np.zeros((2, 2)))
    vec = gymnasium.make_vec("ftnav/Maze-v0", num_envs=2)
    vec.close()
    with pytest.raises(RuntimeError, match="closed"):
        vec.reset()


def test_autoreset_modes():
    from gymnasium.vector import AutoresetMode

    for ok in (AutoresetMode.NEXT_STEP, "NextStep", "next_step"):
        envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, autoreset_mode=ok)
        assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    for ok in (AutoresetMode.SAME_STEP, "same_step"):
        envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, autoreset_mode=ok)
        assert envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    for bad in (AutoresetMode.DISABLED, "sometimes"):
        with pytest.raises(ValueError, match="^autoreset_mode: .*NEXT_STEP.*SAME_STEP"):
            gymnasium.make_vec("ftnav/Maze-v0", num_envs=2, autoreset_mode=bad)


@pytest.mark.parametrize("action", ["ab", ["a", "b"], None, {"left": 1}])
def test_actions_that_are_not_numbers_name_the_argument(action):
    env = ftnav.MazeEnv()
    env.reset(seed=0)
    with pytest.raises((TypeError, ValueError), match="^action: "):
        env.step(action)
    envs = ftnav.MazeVectorEnv(num_envs=2)
    envs.reset(seed=0)
    with pytest.raises((TypeError, ValueError), match="^actions: "):
        envs.step(action)


def test_conversion_errors_name_their_argument():
    p = ftnav.load_policy("simple")
    with pytest.raises((TypeError, ValueError), match="^obs: "):
        p.act("abcdefgh")
    with pytest.raises((TypeError, ValueError), match="^obs: "):
        p.act(np.array([["a"] * 8]))
    with pytest.raises((TypeError, ValueError), match="^weights: "):
        ftnav.policy_from_weights("simple", ["x"] * 3)
    with pytest.raises((TypeError, ValueError), match="^num_envs: "):
        ftnav.MazeVectorEnv(num_envs="4")
    with pytest.raises((TypeError, ValueError), match="^num_threads: "):
        ftnav.MazeVectorEnv(num_envs=2, num_threads=1.5)
    with pytest.raises((TypeError, ValueError), match="^seed: "):
        ftnav.MazeEnv().reset(seed="1")
    with pytest.raises((TypeError, ValueError), match="^perception: "):
        ftnav.MazeEnv(observation="fault-aware", step="fault-tolerant").reset(options={"perception": [0.0] * 5})
    with pytest.raises(ValueError, match="^step: "):
        ftnav.MazeEnv(step="fault-tolerant")
    with pytest.raises(ValueError, match="^step: "):
        ftnav.MazeVectorEnv(num_envs=2, observation="fault-aware", step="fault-tolerant", policy="fault-tolerant")
    ft = ftnav.MazeVectorEnv(num_envs=2, observation="fault-aware", step="fault-tolerant")
    with pytest.raises(ValueError, match="^perception: "):
        ft.reset(seed=0, options={"perception": np.zeros((2, 5))})
    with pytest.raises((TypeError, ValueError), match="^perception: "):
        ft.reset(seed=0, options={"perception": "fast"})
    with pytest.raises(ValueError, match="^obs: "):
        ftnav.load_policy("simple").act(np.zeros(39))
