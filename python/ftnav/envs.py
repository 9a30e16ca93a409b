"""``ftnav/Maze-v0`` and ``ftnav/MazeFaultAware-v0``: one robot in one world."""

from __future__ import annotations

import sys
from types import FrameType
from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np

from . import _ftnav
from ._config import config_args, faults_arg, float_array, seed_arg, world_arg
from .render import draw
from .spaces import action_space, fault_tolerant_observation_space, observation_space

_RESET_OPTIONS = ("fault", "faults", "maze_seed", "perception")

#: The episode length the environments are registered with (``spec.max_episode_steps``):
#: the simulator's default of 60 policy steps.
REGISTERED_MAX_EPISODE_STEPS = 60


def info_arrays(info: Dict[str, Any]) -> Dict[str, Any]:
    """The info dict with its tuples as numpy arrays."""
    info["pose"] = np.array(info["pose"], dtype=np.float64)
    info["working"] = np.array(info["working"], dtype=bool)
    info["readings"] = np.array(info["readings"], dtype=np.float64)
    info["true_ranges"] = np.array(info["true_ranges"], dtype=np.float64)
    return info


def check_episode_limit(max_episode_steps: Optional[int], configured: int) -> None:
    """Refuses a ``max_episode_steps`` the environment cannot honour: longer than its
    episodes (they end at the configured length), or the registered 60 when the
    configuration makes the episodes longer (the time limit would cut them silently)."""
    if max_episode_steps is None:
        return
    if max_episode_steps > configured:
        raise ValueError(
            f"max_episode_steps: {max_episode_steps} is more than the configured episode length "
            f"({configured} policy steps); for longer episodes also pass "
            f"config={{\"episode\": {{\"max_steps\": {max_episode_steps}}}}}"
        )
    if max_episode_steps == REGISTERED_MAX_EPISODE_STEPS and configured > max_episode_steps:
        raise ValueError(
            f"max_episode_steps: the configured episodes last {configured} policy steps but the "
            f"registered time limit is {max_episode_steps}; pass max_episode_steps={configured} to "
            f"gymnasium.make as well"
        )


def _time_limit_around(env: gymnasium.Env) -> Optional[int]:
    """The ``max_episode_steps`` of the :class:`gymnasium.wrappers.TimeLimit` whose
    ``reset`` is calling ``env.reset`` (``gymnasium.make`` adds one), if any.

    A wrapper is not visible from the environment it wraps, so this looks at the callers'
    frames (a handful, once per environment).
    """
    frame: Optional[FrameType] = sys._getframe(2)
    for _ in range(12):
        if frame is None:
            return None
        caller = frame.f_locals.get("self")
        if isinstance(caller, gymnasium.wrappers.TimeLimit) and caller.unwrapped is env:
            limit = getattr(caller, "_max_episode_steps", None)
            return int(limit) if isinstance(limit, int) else None
        frame = frame.f_back
    return None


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
    - **Fault-tolerant step** (``step="fault-tolerant"``, with ``observation="fault-aware"``):
      one step is the fault-tolerant policy's whole step. The action has 8 values: the
      movement (left, right) held for 4 s and rewarded, then the *next* step's three
      perception moves of 1 s each; the observation is the three readings of those
      perception moves (39 values). The first perception moves are made by ``reset``
      (``options={"perception": [6 values]}``, standing still if not given). A perception
      move that collides ends the episode at the following step (which returns the
      collision whatever its action), as in the simulator's own fault-tolerant step.
    - **Reward**: the simulator's step reward, unchanged (SPEC §5: rf × visited cells of
      the 8 × 4 grid; 0 for a step that ends in a collision).
    - **terminated** on a collision, **truncated** at the episode's step limit (60, the
      registered ``spec.max_episode_steps``; longer with ``config={"episode":
      {"max_steps": N}}`` and ``max_episode_steps=N``).
    - **info**: ``pose`` (x, y, θ), ``distance`` (m), ``coverage_cells``, ``working`` (ξ),
      ``detected`` (the detector's ξ̂), ``true_working`` (the true ξ),
      ``step``, ``elapsed`` (s), ``readings`` and ``true_ranges`` (m), ``collided``,
      ``fault`` (the episode's fault scenario). :attr:`episode_seed` is the simulator seed
      of the current episode.

    Arguments: ``fault`` — any ftnav fault spec (``"front"``, ``"dropout:right=0.3"``,
    ``"dead:left+motor:right=0.5@10"``); ``faults`` — a scenario per episode drawn from
    ``"all"`` (the paper's seven masks), a list of names, ``(name, weight)`` pairs or a dict
    of weights, from the episode's seed (``info["fault"]`` names it; the observation does
    not); ``maze_seed`` — a fixed maze (None: a fresh maze per episode, drawn from the
    episode's seed); ``config`` — a simulator TOML path or a dict of the same fields;
    ``world`` — ``"maze"``, ``"arena"``, ``"arena-obstacle"`` or a map file; ``xi`` —
    where the working-sensor flags ξ come from: ``"detected"`` (the online fault
    detector's ξ̂, the default) or ``"oracle"`` (the simulator's truth, the paper's
    protocol). A sensor not trusted reads the maximum range with ξ = 0.
    ``reset(options=...)`` takes ``fault``, ``faults``, ``maze_seed`` for the following
    episodes and ``perception`` for this one.

    Seeds: ``reset(seed=s)`` runs the simulator episode with seed ``s`` (as ``ftnav`` does
    for an episode seed); the following resets without a seed use
    ``ftnav.derive_seed(s, [k])`` for the k-th episode after it.

    The environment pickles (``pickle``, ``copy.deepcopy``, cloudpickle): a restored copy
    continues bit for bit.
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
        faults: Any = None,
        step: str = "wheels",
        xi: Optional[str] = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: unknown render mode {render_mode!r}; valid: rgb_array or None")
        if not isinstance(fault, str):
            raise TypeError(f"fault: expected a fault spec string, got {fault!r}")
        if not isinstance(observation, str):
            raise TypeError(f"observation: expected 'simple' or 'fault-aware', got {observation!r}")
        if not isinstance(step, str):
            raise TypeError(f"step: expected 'wheels' or 'fault-tolerant', got {step!r}")
        path, text = config_args(config)
        self._sim = _ftnav.Sim(
            observation=observation,
            fault=fault,
            maze_seed=seed_arg(maze_seed, "maze_seed"),
            config_path=path,
            config_json=text,
            world=world_arg(world),
            record_trace=render_mode == "rgb_array",
            step=step,
            faults=faults_arg(faults),
            xi=xi,
        )
        self.render_mode = render_mode
        self.observation_kind = observation
        self.step_kind = step
        if step == "fault-tolerant":
            self.observation_space = fault_tolerant_observation_space(self._sim.encoder_bound)
        else:
            self.observation_space = observation_space(observation, self._sim.encoder_bound)
        self.action_space = action_space(step)
        self._seeded = False
        self._limit_checked = False

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        sim_seed = seed_arg(seed, "seed")
        super().reset(seed=sim_seed)
        if not self._limit_checked:
            # gymnasium.make(..., max_episode_steps=N) wraps the env in TimeLimit(N): refuse
            # a limit the episodes cannot honour instead of capping it silently.
            check_episode_limit(_time_limit_around(self), self._sim.max_steps)
            self._limit_checked = True
        perception = None
        if options:
            for key in options:
                if key not in _RESET_OPTIONS:
                    raise ValueError(f"options: unknown key {key!r}; valid: {', '.join(_RESET_OPTIONS)}")
            if "fault" in options:
                if not isinstance(options["fault"], str):
                    raise TypeError(f"fault: expected a fault spec string, got {options['fault']!r}")
                self._sim.set_fault(options["fault"])
            if "faults" in options:
                self._sim.set_faults(faults_arg(options["faults"]))
            if "maze_seed" in options:
                self._sim.set_maze_seed(seed_arg(options["maze_seed"], "maze_seed"))
            if "perception" in options:
                perception = [float(v) for v in float_array(options["perception"], "perception").ravel()]
        if sim_seed is None and not self._seeded:
            sim_seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        obs, info = self._sim.reset(sim_seed, perception)
        return np.array(obs, dtype=np.float64), info_arrays(info)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        a = float_array(action, "action")
        n = self._sim.action_size
        if a.shape != (n,):
            raise ValueError(f"action: expected shape ({n},) (wheel speeds in [-1, 1]), got shape {a.shape}")
        obs, reward, terminated, truncated, info = self._sim.step(a.tolist())
        return np.array(obs, dtype=np.float64), float(reward), bool(terminated), bool(truncated), info_arrays(info)

    def render(self) -> Optional[np.ndarray]:
        if self.render_mode != "rgb_array":
            return None
        return draw(self._sim.render_data())

    def close(self) -> None:
        self._sim.close()
        super().close()

    @property
    def episode_seed(self) -> int:
        """The simulator seed of the current episode (a 64-bit unsigned integer)."""
        return int(self._sim.episode_seed)

    @property
    def scenario(self) -> str:
        """The fault scenario of the current episode."""
        return str(self._sim.scenario)

    @property
    def max_steps(self) -> int:
        """Policy steps per episode."""
        return int(self._sim.max_steps)
