"""``ftnav/Maze-v0`` and ``ftnav/MazeFaultAware-v0``: one robot in one world."""

from __future__ import annotations

from typing import Any, Optional

import gymnasium
import numpy as np

from . import _ftnav
from ._config import config_args, seed_arg, world_arg
from .render import draw
from .spaces import action_space, observation_space

_RESET_OPTIONS = ("fault", "maze_seed")


def info_arrays(info: dict) -> dict:
    """The info dict with its tuples as numpy arrays."""
    info["pose"] = np.array(info["pose"], dtype=np.float64)
    info["working"] = np.array(info["working"], dtype=bool)
    info["readings"] = np.array(info["readings"], dtype=np.float64)
    info["true_ranges"] = np.array(info["true_ranges"], dtype=np.float64)
    return info


class MazeEnv(gymnasium.Env):
    """The obstacle-avoidance and coverage task of ftnav as a Gymnasium environment.

    Every episode runs in the Rust simulator: the robot starts at a random collision-free
    pose; each step holds the action's wheel speeds for 4 s, then reads the sensors.

    - **Observation** (``observation="simple"``, ``ftnav/Maze-v0``): the simple policy's 8
      inputs; ``"fault-aware"`` (``ftnav/MazeFaultAware-v0``): the fault-tolerant policy's
      13 values of a reading (with the working mask ξ and the compass). Bounds in
      :mod:`ftnav.spaces`.
    - **Action**: ``Box(-1, 1, (2,))`` wheel speeds (left, right); each becomes
      ``round(50 a)`` motor units (0.048 m/s at 50).
    - **Reward**: the simulator's step reward, unchanged (SPEC §5: rf × visited cells of
      the 8 × 4 grid; 0 for a step that ends in a collision).
    - **terminated** on a collision, **truncated** at the episode's step limit (60).
    - **info**: ``pose`` (x, y, θ), ``distance`` (m), ``coverage_cells``, ``working`` (ξ),
      ``step``, ``elapsed`` (s), ``readings`` and ``true_ranges`` (m), ``collided``.
      :attr:`episode_seed` is the simulator seed of the current episode.

    Arguments: ``fault`` — any ftnav fault spec (``"front"``, ``"dropout:right=0.3"``,
    ``"dead:left+motor:right=0.5@10"``); ``maze_seed`` — a fixed maze (None: a fresh maze
    per episode, drawn from the episode's seed); ``config`` — a simulator TOML path or a
    dict of the same fields; ``world`` — ``"maze"``, ``"arena"``, ``"arena-obstacle"`` or
    a map file. ``reset(options=...)`` takes ``fault`` and ``maze_seed`` for the following
    episodes.

    Seeds: ``reset(seed=s)`` runs the simulator episode with seed ``s`` (as ``ftnav`` does
    for an episode seed); the following resets without a seed use
    ``ftnav.derive_seed(s, [k])`` for the k-th episode after it.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        render_mode: Optional[str] = None,
        fault: str = "none",
        maze_seed: Optional[int] = None,
        config: Any = None,
        world: Any = None,
        observation: str = "simple",
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: unknown render mode {render_mode!r}; valid: rgb_array or None")
        if not isinstance(fault, str):
            raise TypeError(f"fault: expected a fault spec string, got {fault!r}")
        if not isinstance(observation, str):
            raise TypeError(f"observation: expected 'simple' or 'fault-aware', got {observation!r}")
        path, text = config_args(config)
        self._sim = _ftnav.Sim(
            observation=observation,
            fault=fault,
            maze_seed=seed_arg(maze_seed, "maze_seed"),
            config_path=path,
            config_json=text,
            world=world_arg(world),
            record_trace=render_mode == "rgb_array",
        )
        self.render_mode = render_mode
        self.observation_kind = observation
        self.observation_space = observation_space(observation, self._sim.encoder_bound)
        self.action_space = action_space()
        self._seeded = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if options:
            for key in options:
                if key not in _RESET_OPTIONS:
                    raise ValueError(f"options: unknown key {key!r}; valid: {', '.join(_RESET_OPTIONS)}")
            if "fault" in options:
                if not isinstance(options["fault"], str):
                    raise TypeError(f"fault: expected a fault spec string, got {options['fault']!r}")
                self._sim.set_fault(options["fault"])
            if "maze_seed" in options:
                self._sim.set_maze_seed(seed_arg(options["maze_seed"], "maze_seed"))
        sim_seed = seed_arg(seed, "seed")
        if sim_seed is None and not self._seeded:
            sim_seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        obs, info = self._sim.reset(sim_seed)
        return np.array(obs, dtype=np.float64), info_arrays(info)

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action: expected shape (2,) (left, right wheel speeds in [-1, 1]), got shape {a.shape}")
        obs, reward, terminated, truncated, info = self._sim.step(float(a[0]), float(a[1]))
        return np.array(obs, dtype=np.float64), float(reward), bool(terminated), bool(truncated), info_arrays(info)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return draw(self._sim.render_data())

    @property
    def episode_seed(self) -> int:
        """The simulator seed of the current episode (a 64-bit unsigned integer)."""
        return self._sim.episode_seed

    @property
    def max_steps(self) -> int:
        """Policy steps per episode."""
        return self._sim.max_steps
