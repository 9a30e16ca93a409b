"""The batched vector env: N environments stepped inside Rust, in parallel, GIL released."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _ftnav
from ._config import config_args, fault_list, seed_arg, world_arg
from .spaces import action_space, observation_space

_RESET_OPTIONS = ("fault", "maze_seed")


class MazeVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`ftnav.MazeEnv` in one Rust object.

    ``gymnasium.make_vec("ftnav/Maze-v0", num_envs=N)`` returns this class (the
    registration's ``vector_entry_point``). ``step`` hands the whole batch of actions to
    Rust, which steps the environments on ``num_threads`` worker threads (None: one per
    core) with the GIL released, and returns numpy arrays.

    Autoreset is Gymnasium's next-step mode (``metadata["autoreset_mode"]``): after an
    episode ends, the next ``step`` resets that environment, ignores its action and returns
    the new episode's first observation with reward 0 and both flags false.

    ``fault`` is one fault spec for all environments or a list with one per environment;
    ``reset(seed=s)`` seeds environment i with ``s + i`` (a list gives each its own).
    ``info`` holds arrays ``pose`` (N × 3), ``distance``, ``coverage_cells``, ``step``,
    ``working`` (N × 3), each with its ``_key`` mask.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        fault: Union[str, Sequence[str]] = "none",
        maze_seed: Optional[int] = None,
        config: Any = None,
        world: Any = None,
        observation: str = "simple",
        num_threads: Optional[int] = None,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None:
            raise ValueError("render_mode: the vector env does not render; use gymnasium.make for pictures")
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs: expected a positive integer, got {num_envs!r}")
        if num_threads is not None and (not isinstance(num_threads, int) or num_threads < 1):
            raise ValueError(f"num_threads: expected a positive integer or None, got {num_threads!r}")
        path, text = config_args(config)
        self._sim = _ftnav.VecSim(
            num_envs,
            observation=observation,
            faults=fault_list(fault),
            maze_seed=seed_arg(maze_seed, "maze_seed"),
            config_path=path,
            config_json=text,
            world=world_arg(world),
            num_threads=num_threads,
        )
        self.num_envs = num_envs
        self.render_mode = None
        self.observation_kind = observation
        self.single_observation_space = observation_space(observation, self._sim.encoder_bound)
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._dim = self._sim.observation_size
        self._seeded = False

    @property
    def num_threads(self) -> int:
        """Worker threads stepping the batch."""
        return self._sim.num_threads

    def reset(self, *, seed: Union[None, int, Sequence[Optional[int]]] = None, options: Optional[dict] = None):
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
        if options:
            for key in options:
                if key not in _RESET_OPTIONS:
                    raise ValueError(f"options: unknown key {key!r}; valid: {', '.join(_RESET_OPTIONS)}")
            if "fault" in options:
                self._sim.set_faults(fault_list(options["fault"]))
            if "maze_seed" in options:
                self._sim.set_maze_seed(seed_arg(options["maze_seed"], "maze_seed"))
        n = self.num_envs
        if seed is None:
            if self._seeded:
                seeds = [None] * n
            else:
                seeds = [int(s) for s in self.np_random.integers(0, 2**63, size=n)]
        elif isinstance(seed, (int, np.integer)):
            base = seed_arg(int(seed), "seed")
            seeds = [(base + i) % 2**64 for i in range(n)]
        else:
            seeds = [seed_arg(s, "seed") for s in seed]
            if len(seeds) != n:
                raise ValueError(f"seed: expected {n} seeds (one per environment), got {len(seeds)}")
        self._seeded = True
        out = self._sim.reset(seeds)
        obs, _, _, _, info = self._unpack(out)
        return obs, info

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 2):
            raise ValueError(
                f"actions: expected shape ({self.num_envs}, 2) (left, right wheel speeds in [-1, 1] per env), got shape {a.shape}"
            )
        return self._unpack(self._sim.step(np.ascontiguousarray(a).tobytes()))

    def _unpack(self, out: dict):
        n = self.num_envs
        self._episode_seeds = out["episode_seed"]
        obs = np.frombuffer(out["obs"], dtype=np.float64).reshape(n, self._dim)
        reward = np.frombuffer(out["reward"], dtype=np.float64)
        terminated = np.frombuffer(out["terminated"], dtype=np.bool_)
        truncated = np.frombuffer(out["truncated"], dtype=np.bool_)
        mask = np.ones(n, dtype=np.bool_)
        info = {
            "pose": np.frombuffer(out["pose"], dtype=np.float64).reshape(n, 3),
            "_pose": mask,
            "distance": np.frombuffer(out["distance"], dtype=np.float64),
            "_distance": mask,
            "coverage_cells": np.frombuffer(out["coverage_cells"], dtype=np.float64),
            "_coverage_cells": mask,
            "step": np.frombuffer(out["step"], dtype=np.float64),
            "_step": mask,
            "working": np.frombuffer(out["working"], dtype=np.bool_).reshape(n, 3),
            "_working": mask,
        }
        return obs, reward, terminated, truncated, info

    @property
    def episode_seeds(self) -> np.ndarray:
        """The simulator seed of each environment's current episode (uint64)."""
        return np.frombuffer(self._episode_seeds, dtype=np.uint64).copy()

    def close_extras(self, **kwargs):
        self._sim = None
