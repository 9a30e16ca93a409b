"""The simulator settings of ``ftnav.train`` and ``ftnav.evaluate``: ``config`` (a dict or a
TOML path) is read over the run's base — the preset's training simulator for training —
and ``xi`` sets where the working-sensor flags come from, as ``--config`` and ``--xi`` do
on the command line."""

import json

import ftnav

# The smallest run the trainer accepts: what is checked is the configuration it ran with.
TINY = dict(
    generations=1,
    fine_tune=0,
    population=2,
    episodes_per_candidate=1,
    restarts=0,
    hall_of_fame=1,
    validation_episodes=1,
)


def trained_sim(out, **kwargs):
    """The simulator configuration of a tiny run, as its policy.json records it."""
    ftnav.train("simple", out=out, seed=2, threads=2, **TINY, **kwargs)
    return json.loads((out / "policy.json").read_text())["config"]["sim"]


def test_a_dict_config_keeps_the_presets_reward_unless_it_overrides_it(tmp_path):
    preset = trained_sim(tmp_path / "preset")
    reward = preset["reward"]
    # The ftnav preset's simple policy trains on its own reward.
    assert (reward["collision_penalty"], reward["distance_reward"], reward["new_map_cell_reward"]) == (400, 25, 1)
    kept = trained_sim(tmp_path / "kept", config={"episode": {"max_steps": 30}})
    assert kept["reward"] == reward
    assert kept["episode"]["max_steps"] == 30
    assert kept["episode"]["step_seconds"] == preset["episode"]["step_seconds"]
    over = trained_sim(tmp_path / "over", config={"reward": {"collision_penalty": 50.0}})
    assert over["reward"]["collision_penalty"] == 50
    assert over["reward"]["distance_reward"] == 25 and over["reward"]["new_map_cell_reward"] == 1
    # A TOML file of the same fields is read over the preset in the same way.
    toml = tmp_path / "reward.toml"
    toml.write_text("[reward]\ncollision_penalty = 50.0\n")
    assert trained_sim(tmp_path / "toml", config=toml) == over
    # The paper preset's base is SPEC's reward.
    paper = trained_sim(tmp_path / "paper", preset="paper", config={"episode": {"max_steps": 30}})
    assert paper["reward"]["collision_penalty"] == 0 and paper["reward"]["distance_reward"] == 0


def test_xi_sets_where_the_flags_come_from_in_training_and_evaluation(tmp_path):
    assert trained_sim(tmp_path / "told")["detection"]["xi"] == "oracle"
    assert trained_sim(tmp_path / "detected", xi="detected")["detection"]["xi"] == "detected"
    told = ftnav.evaluate("fault-tolerant", faults="front", episodes=2, xi="oracle")
    assert told["config"]["sim"]["detection"]["xi"] == "oracle"
    assert told["results"][0]["xi"] == "oracle"
    detected = ftnav.evaluate("fault-tolerant", faults="front", episodes=2)
    assert detected["config"]["sim"]["detection"]["xi"] == "detected"
