"""The batched vector env: N environments stepped inside Rust, in parallel, GIL released."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _ftnav
from ._config import config_args, fault_list, faults_arg, float_array, positive_int, seed_arg, world_arg
from .envs import REGISTERED_MAX_EPISODE_STEPS, check_episode_limit
from .spaces import action_space, batched_action_space, fault_tolerant_observation_space, observation_space

_RESET_OPTIONS = ("fault", "faults", "maze_seed", "perception")


def _autoreset_arg(mode: Any) -> AutoresetMode:
    """The autoreset mode: Gymnasium's next-step (default) or same-step mode."""
    if mode is None:
        return AutoresetMode.NEXT_STEP
    m: Optional[AutoresetMode] = None
    if isinstance(mode, AutoresetMode):
        m = mode
    elif isinstance(mode, str):
        key = mode.replace("_", "").lower()
        m = next((a for a in AutoresetMode if key in (a.value.lower(), a.name.replace("_", "").lower())), None)
    if m not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
        raise ValueError(
            f"autoreset_mode: {mode!r} is not supported; valid: AutoresetMode.NEXT_STEP (\"next_step\", "
            "the default) or AutoresetMode.SAME_STEP (\"same_step\") (use gymnasium.vector.SyncVectorEnv "
            "over ftnav.MazeEnv for DISABLED)"
        )
    return m


def _layout(n: int, dim: int) -> Dict[str, Tuple[int, int, int]]:
    """Where each array lies in the buffer a step of ``n`` envs returns (the order of
    ``batch.rs``'s ``pack``): (block, start, stop) in the block's elements, the blocks
    being the float64 arrays (0), the episode seeds (1, uint64), the scenarios (2,
    uint32) and the flags (3, bool)."""
    f64 = [("obs", n * dim), ("reward", n), ("pose", 3 * n), ("distance", n), ("coverage_cells", n), ("step", n)]
    out, at = {}, 0
    for name, count in f64:
        out[name] = (0, at, at + count)
        at += count
    out["episode_seed"] = (1, 0, n)
    out["scenario"] = (2, 0, n)
    for k, (name, count) in enumerate([("terminated", n), ("truncated", n), ("working", 3 * n)]):
        start = (0, n, 2 * n)[k]
        out[name] = (3, start, start + count)
    return out


def _blocks(buf: bytearray, n: int, dim: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The four typed blocks of a step's buffer (views of it)."""
    n64 = n * (dim + 7)
    f = np.frombuffer(buf, np.float64, n64, 0)
    seeds = np.frombuffer(buf, np.uint64, n, 8 * n64)
    scenario = np.frombuffer(buf, np.uint32, n, 8 * (n64 + n))
    flags = np.frombuffer(buf, np.bool_, 5 * n, 8 * (n64 + n) + 4 * n)
    return f, seeds, scenario, flags


class MazeVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`ftnav.MazeEnv` in one Rust object.

    ``gymnasium.make_vec("ftnav/Maze-v0", num_envs=N)`` returns this class (the
    registration's ``vector_entry_point``). ``step`` hands the whole batch of actions to
    Rust, which steps the environments on ``num_threads`` worker threads (None: one per
    core) with the GIL released, and returns numpy arrays.

    Autoreset (``metadata["autoreset_mode"]``) is Gymnasium's next-step mode by default:
    after an episode ends, the next ``step`` resets that environment, ignores its action
    and returns the new episode's first observation with reward 0 and both flags false.
    ``autoreset_mode=AutoresetMode.SAME_STEP`` resets in the step that ends the episode:
    that step returns the new episode's first observation with the ending step's reward
    and flags, and ``info["final_obs"]`` (N × D, rows valid where ``info["_final_obs"]``)
    and ``info["final_info"]`` hold the ended episodes' last observation and info.

    ``fault`` is one fault spec for all environments or a list with one per environment;
    ``faults`` draws a scenario per episode in every environment (``"all"``, names,
    ``(name, weight)`` pairs or a dict of weights), named in ``info["fault"]``.
    ``reset(seed=s)`` seeds environment i with ``s + i`` (a list gives each its own).
    ``policy`` (a :class:`ftnav.Policy` or a policy name) steps the batch inside Rust:
    ``step(None)`` then runs one step of the policy in every environment (the
    fault-tolerant policies with their perception moves). ``step="fault-tolerant"`` is
    the fault-tolerant step interface of :class:`ftnav.MazeEnv`: ``reset(options=
    {"perception": (N, 6)})`` gives the first perception moves, and at an autoreset the
    action's perception moves (values 3–8) are the new episode's first ones. ``max_episode_steps``
    shortens the episodes (at most the configured length); with a policy the episodes
    last the policy's ``steps_per_episode`` of its own ``step_seconds`` (as in ``ftnav
    eval``) unless a limit other than the registered 60 is given.

    ``info`` holds arrays ``pose`` (N × 3), ``distance``, ``coverage_cells``, ``step``,
    ``working`` (N × 3) and ``fault`` (the scenario names), each with its ``_key`` mask.

    The vector env pickles (``pickle``, ``copy.deepcopy``, cloudpickle) and continues bit
    for bit after a restore.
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
        faults: Any = None,
        policy: Any = None,
        step: str = "wheels",
        max_episode_steps: Optional[int] = None,
        autoreset_mode: Any = None,
        xi: Optional[str] = None,
    ):
        if render_mode is not None:
            raise ValueError("render_mode: the vector env does not render; use gymnasium.make for pictures")
        num_envs = positive_int(num_envs, "num_envs") or 1
        num_threads = positive_int(num_threads, "num_threads", allow_none=True)
        mode = _autoreset_arg(autoreset_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        same_step = mode == AutoresetMode.SAME_STEP
        if policy is not None and not isinstance(policy, _ftnav.Policy):
            from . import load_policy

            policy = load_policy(policy)
        path, text = config_args(config)

        def build(max_steps: Optional[int] = None) -> Any:
            return _ftnav.VecSim(
                num_envs,
                observation=observation,
                faults=fault_list(fault),
                maze_seed=seed_arg(maze_seed, "maze_seed"),
                config_path=path,
                config_json=text,
                world=world_arg(world),
                num_threads=num_threads,
                sample=faults_arg(faults),
                policy=policy,
                step=step,
                max_steps=max_steps,
                same_step=same_step,
                xi=xi,
            )

        sim = build()
        if policy is not None and max_episode_steps == REGISTERED_MAX_EPISODE_STEPS:
            # make_vec passes the registered limit; a policy runs its own episode length
            # (its steps_per_episode, as in ftnav eval) unless another limit is given.
            max_episode_steps = None
        if max_episode_steps is not None:
            limit = positive_int(max_episode_steps, "max_episode_steps")
            check_episode_limit(limit, sim.max_steps)
            if limit != sim.max_steps:
                sim = build(limit)
        self._sim = sim
        self.num_envs = num_envs
        self.render_mode = None
        self.observation_kind = observation
        self.step_kind = step
        if step == "fault-tolerant":
            self.single_observation_space = fault_tolerant_observation_space(sim.encoder_bound)
        else:
            self.single_observation_space = observation_space(observation, sim.encoder_bound)
        self.single_action_space = action_space(step)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batched_action_space(self.single_action_space, num_envs)
        self._dim = sim.observation_size
        self._adim = sim.action_size
        self._seeded = False
        self._mask = np.ones(num_envs, dtype=np.bool_)
        self._layout = _layout(num_envs, self._dim)
        self._fault_table()

    @property
    def num_threads(self) -> int:
        """Worker threads stepping the batch."""
        return int(self._sim.num_threads)

    @property
    def max_steps(self) -> int:
        """Policy steps per episode."""
        return int(self._sim.max_steps)

    def _fault_table(self) -> None:
        """The scenario names of every environment, flat, and each environment's offset."""
        names: List[List[str]] = self._sim.fault_names()
        self._fault_names = np.array([n for env in names for n in env], dtype=object)
        self._fault_offsets = np.cumsum([0] + [len(env) for env in names[:-1]]).astype(np.int64)
        # Every env with one fixed scenario: the names never change.
        self._fixed_faults = self._fault_names.copy() if all(len(env) == 1 for env in names) else None

    def reset(
        self,
        *,
        seed: Union[None, int, Sequence[Optional[int]]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=seed_arg(seed, "seed"))
        perception: Optional[bytes] = None
        if options:
            for key in options:
                if key not in _RESET_OPTIONS:
                    raise ValueError(f"options: unknown key {key!r}; valid: {', '.join(_RESET_OPTIONS)}")
            if "perception" in options:
                p = float_array(options["perception"], "perception")
                if p.shape != (self.num_envs, 6):
                    raise ValueError(f"perception: expected shape ({self.num_envs}, 6), got shape {p.shape}")
                perception = p.tobytes()
            if "fault" in options:
                self._sim.set_faults(fault_list(options["fault"]))
            if "faults" in options:
                self._sim.set_sample(faults_arg(options["faults"]))
            if "maze_seed" in options:
                self._sim.set_maze_seed(seed_arg(options["maze_seed"], "maze_seed"))
            self._fault_table()
        n = self.num_envs
        seeds: List[Optional[int]]
        if seed is None:
            if self._seeded:
                seeds = [None] * n
            else:
                seeds = [int(s) for s in self.np_random.integers(0, 2**63, size=n)]
        elif isinstance(seed, (int, np.integer)):
            base = seed_arg(int(seed), "seed")
            assert base is not None
            seeds = [(base + i) % 2**64 for i in range(n)]
        else:
            seeds = [seed_arg(s, "seed") for s in seed]
            if len(seeds) != n:
                raise ValueError(f"seed: expected {n} seeds (one per environment), got {len(seeds)}")
        self._seeded = True
        out = self._sim.reset(seeds, perception)
        obs, _, _, _, info = self._unpack(out)
        return obs, info

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        if actions is None and self._sim.has_policy:
            return self._unpack(self._sim.step(None))
        a = float_array(actions, "actions")
        if a.shape != (self.num_envs, self._adim):
            raise ValueError(
                f"actions: expected shape ({self.num_envs}, {self._adim}) (wheel speeds in [-1, 1] per env), got shape {a.shape}"
            )
        return self._unpack(self._sim.step(a.tobytes()))

    def _names(self, scenario: np.ndarray) -> np.ndarray:
        if self._fixed_faults is not None:
            return self._fixed_faults.copy()
        names: np.ndarray = self._fault_names[self._fault_offsets + scenario]
        return names

    def _arrays(self, buf: bytearray, mask: np.ndarray) -> Tuple[Dict[str, np.ndarray], Dict[str, Any]]:
        """The arrays of one step's buffer (views of it, see ``_layout``) and their info dict."""
        n = self.num_envs
        blocks = _blocks(buf, n, self._dim)
        a = {k: blocks[b][lo:hi] for k, (b, lo, hi) in self._layout.items()}
        info = {
            "pose": a["pose"].reshape(n, 3),
            "_pose": mask,
            "distance": a["distance"],
            "_distance": mask,
            "coverage_cells": a["coverage_cells"],
            "_coverage_cells": mask,
            "step": a["step"],
            "_step": mask,
            "working": a["working"].reshape(n, 3),
            "_working": mask,
            "fault": self._names(a["scenario"]),
            "_fault": mask,
        }
        return a, info

    def _unpack(self, out: Tuple[bytearray, Optional[bytearray]]) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        # Every step returns new buffers: the arrays of a step are never overwritten by
        # the next one.
        buf, finals = out
        a, info = self._arrays(buf, self._mask)
        self._episode_seeds = a["episode_seed"]
        obs = a["obs"].reshape(self.num_envs, self._dim)
        if finals is not None:
            n = self.num_envs
            ended = np.frombuffer(finals, dtype=np.bool_, count=n, offset=len(buf))
            f, final_info = self._arrays(finals, ended)
            info["final_obs"] = f["obs"].reshape(n, self._dim)
            info["_final_obs"] = ended
            info["final_info"] = final_info
            info["_final_info"] = ended
        return obs, a["reward"], a["terminated"], a["truncated"], info

    @property
    def episode_seeds(self) -> np.ndarray:
        """The simulator seed of each environment's current episode (uint64)."""
        return self._episode_seeds.copy()

    def close_extras(self, **kwargs: Any) -> None:
        self._sim.close()
