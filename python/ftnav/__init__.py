"""ftnav from Python: Gymnasium environments over the Rust simulator, a batched vector
env, the shipped and trained policies, the evaluation protocol and the trainer.

Importing ``ftnav`` registers the Gymnasium environments

- ``ftnav/Maze-v0``: the simple policy's task (8 observations),
- ``ftnav/MazeFaultAware-v0``: the same task observed as the fault-tolerant policy sees
  it (working mask ξ and compass, 13 observations),

both with the vector entry point :class:`ftnav.vector.MazeVectorEnv`, so
``gymnasium.make_vec(id, num_envs=N)`` steps all N environments inside Rust.
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import gymnasium

try:
    from . import _ftnav
except ImportError as _e:  # pragma: no cover - only without the compiled module
    raise ImportError(
        f"ftnav: the compiled module ftnav._ftnav is missing next to {os.path.dirname(__file__)}; "
        "this is probably the source folder python/ftnav/ shadowing the installed package "
        "(Python puts the working folder first on sys.path). Install with `pip install ./python` "
        "and run from another folder; Ray workers started from inside python/ need a "
        "runtime_env whose working_dir is another folder (see examples/ray_sweep.py)"
    ) from _e
from ._config import config_args, fault_list, float_array, seed_arg, world_arg
from ._ftnav import MASK_NAMES, Policy, derive_seed
from .envs import REGISTERED_MAX_EPISODE_STEPS, MazeEnv
from .vector import MazeVectorEnv

__version__ = _ftnav.__version__
__all__ = [
    "MASK_NAMES",
    "REGISTERED_MAX_EPISODE_STEPS",
    "MazeEnv",
    "MazeVectorEnv",
    "Policy",
    "derive_seed",
    "evaluate",
    "load_policy",
    "policy_from_weights",
    "train",
]

ENV_IDS = {"ftnav/Maze-v0": "simple", "ftnav/MazeFaultAware-v0": "fault-aware"}

for _id, _kind in ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id,
            entry_point="ftnav.envs:MazeEnv",
            vector_entry_point="ftnav.vector:MazeVectorEnv",
            max_episode_steps=REGISTERED_MAX_EPISODE_STEPS,
            kwargs={"observation": _kind},
        )


def load_policy(path_or_name: Union[str, "os.PathLike[str]"]) -> Policy:
    """A policy by name (``simple``, ``fault-tolerant``, ``paper-simple``,
    ``paper-fault-tolerant``: the shipped trained ones; ``braitenberg``, ``reactive``) or
    from a policy file (``policy.json`` of ``ftnav train``).

    ``policy.act(obs)`` maps an observation of ``ftnav/Maze-v0`` (or
    ``ftnav/MazeFaultAware-v0``) to an action of the environment.
    """
    if not isinstance(path_or_name, (str, os.PathLike)):
        raise TypeError(f"policy: expected a policy name or a policy file path, got {path_or_name!r}")
    return _ftnav.load_policy(os.fspath(path_or_name))


def policy_from_weights(architecture: str, weights: Sequence[float]) -> Policy:
    """A learned policy (``simple`` or ``fault-tolerant``) from flat weights in the layout of
    ``policy.json`` (each dense layer's row-major weights, then its biases)."""
    if not isinstance(architecture, str):
        raise TypeError(f"architecture: expected 'simple' or 'fault-tolerant', got {architecture!r}")
    values = float_array(weights, "weights")
    if values.ndim != 1:
        raise ValueError(f"weights: expected a flat sequence of numbers, got shape {values.shape}")
    return _ftnav.policy_from_weights(architecture, values.tolist())


def _fault_names(faults: Union[str, Sequence[str]]) -> List[str]:
    if isinstance(faults, str):
        if faults.strip() == "all":
            return list(MASK_NAMES)
        return [f.strip() for f in faults.split(",")]
    return fault_list(faults, "faults")


def evaluate(
    policies: Union[str, Policy, Sequence[Union[str, Policy]]],
    faults: Union[str, Sequence[str]] = "none",
    *,
    episodes: int = 100,
    seed: int = 1,
    maze_seed: int = 2019,
    held_out: int = 0,
    config: Any = None,
    world: Any = None,
    xi: Optional[str] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Runs ``ftnav eval``'s protocol and returns the data of its ``results.json``.

    ``policies``: names, policy-file paths or :class:`Policy` objects; ``faults``: fault
    specs (a list, a comma-separated string, or ``"all"`` for the paper's seven masks).
    Episodes run in the fixed test maze ``maze_seed`` (and ``held_out`` more mazes),
    ``episodes`` per maze, seeded as ``ftnav eval --seed``, in the evaluation simulator
    (SPEC §5's reward) with ``config`` (a TOML path or a dict of the same fields) read over
    it, ``world`` and ``xi`` (``"detected"``, the default, or ``"oracle"``, as ``ftnav eval
    --xi``); the defaults are the command line's, and the result is bit-identical to it for
    any thread count (only ``command_line`` and ``timing`` differ).
    """
    if isinstance(policies, (str, os.PathLike, Policy)):
        policies = [policies]
    items = [os.fspath(p) if isinstance(p, os.PathLike) else p for p in policies]
    path, text = config_args(config)
    out = _ftnav.evaluate_json(
        items,
        _fault_names(faults),
        episodes=episodes,
        seed=seed_arg(seed, "seed"),
        maze_seed=seed_arg(maze_seed, "maze_seed"),
        held_out=held_out,
        config_path=path,
        config_json=text,
        world=world_arg(world),
        xi=xi,
        threads=threads,
        command_line=[sys.executable, *sys.argv],
    )
    result: Dict[str, Any] = json.loads(out)
    return result


def train(
    policy: str = "simple",
    *,
    out: Union[str, "os.PathLike[str]"],
    seed: int = 1,
    preset: str = "ftnav",
    generations: Optional[int] = None,
    fine_tune: Optional[int] = None,
    population: Optional[int] = None,
    episodes_per_candidate: Optional[int] = None,
    faults: Union[None, str, Sequence[str]] = None,
    restarts: Optional[int] = None,
    hall_of_fame: Optional[int] = None,
    validation_episodes: Optional[int] = None,
    config: Any = None,
    xi: Optional[str] = None,
    threads: Optional[int] = None,
    checkpoint_every: int = 10,
    on_generation: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Policy:
    """Trains a policy with ftnav's Rust trainer (CMA-ES) and returns it.

    The settings start from ``preset`` (``ftnav`` or ``paper``, as ``ftnav train
    --preset``) and the keyword arguments override them: ``config`` (a TOML path or a dict
    of simulator settings) is read over the preset's training simulator, so that what it
    leaves out — the preset's reward, for one — stays the preset's, and ``xi``
    (``"oracle"`` or ``"detected"``, as ``ftnav train --xi``) sets where the policy's
    working-sensor flags come from in training. The run writes
    ``out/checkpoint.json`` every ``checkpoint_every`` generations, ``out/training.csv``
    and finally ``out/policy.json``, in the formats of ``ftnav train``: a run is continued
    by calling ``train`` again with the same ``out`` and settings, or by
    ``ftnav train --resume out``. Ctrl-C saves a checkpoint and raises
    ``KeyboardInterrupt``. ``on_generation(record)`` is called with each generation's row
    of ``training.csv`` as a dict.
    """
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out: expected a folder path, got {out!r}")
    path, text = config_args(config)
    return _ftnav.train(
        os.fspath(out),
        policy=policy,
        seed=seed_arg(seed, "seed"),
        preset=preset,
        generations=generations,
        fine_tune=fine_tune,
        population=population,
        episodes_per_candidate=episodes_per_candidate,
        faults=None if faults is None else _fault_names(faults),
        restarts=restarts,
        hall_of_fame=hall_of_fame,
        validation_episodes=validation_episodes,
        config_path=path,
        config_json=text,
        xi=xi,
        threads=threads,
        checkpoint_every=checkpoint_every,
        on_generation=on_generation,
    )
