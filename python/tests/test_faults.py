"""Per-episode fault sampling: a scenario drawn per episode from the episode's seed, in the
single and the vector env, named in info and hidden from the observation."""

from collections import Counter

import gymnasium
import numpy as np
import pytest

import ftnav

XI = {"none": [1, 1, 1], "right": [0, 1, 1], "front": [1, 0, 1], "left": [1, 1, 0],
      "front+right": [0, 0, 1], "sides": [0, 1, 0], "front+left": [1, 0, 0]}


def test_all_draws_every_mask_and_info_names_it():
    # ξ told (the oracle): the observation's flags are the drawn mask from the reset on.
    env = gymnasium.make("ftnav/MazeFaultAware-v0", faults="all", xi="oracle")
    env.reset(seed=0)
    seen = Counter()
    for _ in range(140):
        obs, info = env.reset()
        seen[info["fault"]] += 1
        assert list(obs[:3]) == XI[info["fault"]]
        assert info["fault"] == env.unwrapped.scenario
    assert set(seen) == set(ftnav.MASK_NAMES) and min(seen.values()) >= 8


def test_the_draw_is_a_function_of_the_episode_seed():
    a, b = ftnav.MazeEnv(faults="all"), ftnav.MazeEnv(faults=ftnav.MASK_NAMES)
    for s in range(30):
        assert a.reset(seed=s)[1]["fault"] == b.reset(seed=s)[1]["fault"]
    names = {ftnav.MazeEnv(faults="all").reset(seed=s)[1]["fault"] for s in range(30)}
    assert len(names) > 3


def test_weights_and_zero_weights():
    env = ftnav.MazeEnv(faults=[("none", 0.0), ("front", 3.0), ("left", 1.0)])
    draws = Counter(env.reset(seed=s)[1]["fault"] for s in range(400))
    assert "none" not in draws and 240 < draws["front"] < 360
    env = ftnav.MazeEnv(faults={"dropout:right=0.3": 1})
    assert env.reset(seed=0)[1]["fault"] == "dropout:right=0.3"


def test_reset_option_switches_between_fixed_and_sampled():
    env = ftnav.MazeEnv(fault="front")
    assert env.reset(seed=0)[1]["fault"] == "front"
    names = {env.reset(seed=s, options={"faults": "all"})[1]["fault"] for s in range(40)}
    assert len(names) > 3
    assert env.reset(seed=0, options={"fault": "left"})[1]["fault"] == "left"


def test_vector_env_draws_as_the_single_envs():
    n = 6
    envs = ftnav.MazeVectorEnv(num_envs=n, faults="all", observation="fault-aware", xi="oracle")
    singles = [
        ftnav.MazeEnv(faults="all", observation="fault-aware", xi="oracle") for _ in range(n)
    ]
    obs, info = envs.reset(seed=20)
    expect = [e.reset(seed=20 + i)[1]["fault"] for i, e in enumerate(singles)]
    assert list(info["fault"]) == expect and info["_fault"].all()
    for row, name in zip(obs, info["fault"]):
        assert list(row[:3]) == XI[name]
    rng = np.random.default_rng(0)
    changed = False
    for _ in range(60):
        _, _, term, trunc, info2 = envs.step(rng.uniform(-1, 1, (n, 2)))
        changed |= list(info2["fault"]) != expect
    assert changed  # later episodes draw again


@pytest.mark.parametrize("bad, message", [
    ("frnt", "^faults: unknown fault scenario"),
    ([("front", -1.0)], "^faults: the weight"),
    ([("front", 0.0)], "^faults: at least one weight"),
    ([], "^faults: give at least one"),
])
def test_bad_fault_samples(bad, message):
    with pytest.raises(ValueError, match=message):
        ftnav.MazeEnv(faults=bad)
    with pytest.raises(ValueError, match=message):
        ftnav.MazeVectorEnv(num_envs=2, faults=bad)


def test_bad_fault_sample_types():
    with pytest.raises(TypeError, match="^faults: "):
        ftnav.MazeEnv(faults=[("front", "heavy")])
    with pytest.raises(TypeError, match="^faults: "):
        ftnav.MazeEnv(faults=3)


def test_xi_is_a_keyword_of_both_envs_and_detection_is_in_info():
    # A dead front sensor: told from the first reading, detected from the third.
    told = gymnasium.make("ftnav/MazeFaultAware-v0", fault="front", xi="oracle")
    found = gymnasium.make("ftnav/MazeFaultAware-v0", fault="front", xi="detected")
    _, i_told = told.reset(seed=3)
    _, i_found = found.reset(seed=3)
    assert tuple(i_told["working"]) == (True, False, True)
    assert tuple(i_found["working"]) == (True, True, True)
    assert tuple(i_found["true_working"]) == (True, False, True)
    for _ in range(2):
        _, _, _, _, i_found = found.step(np.array([0.4, 0.4], dtype=np.float32))
    assert tuple(i_found["detected"]) == (True, False, True)
    assert tuple(i_found["working"]) == (True, False, True)
    vec = ftnav.MazeVectorEnv(num_envs=2, fault="front", observation="fault-aware", xi="oracle")
    obs, _ = vec.reset(seed=1)
    assert [list(row[:3]) for row in obs] == [[1, 0, 1], [1, 0, 1]]
    with pytest.raises(ValueError, match="xi"):
        gymnasium.make("ftnav/Maze-v0", xi="told")
