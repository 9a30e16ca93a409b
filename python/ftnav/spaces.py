"""Observation and action spaces of the environments (documented bounds)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from ._ftnav import observation_fields

#: Names of the 8 values of ``ftnav/Maze-v0``'s observation (the simple policy's inputs,
#: SPEC §6): readings o = range / 4 m of the right, front and left sensors, their change
#: since the previous reading, and the encoders' mean wheel speeds of the last move divided
#: by the motor maximum 50 (left, right). Taken from the simulator (``observation_fields``).
SIMPLE_OBSERVATION = tuple(f[0] for f in observation_fields("simple"))

#: Names of the 13 values of ``ftnav/MazeFaultAware-v0``'s observation (one reading of the
#: fault-tolerant policy's fusion network): the working-sensor mask ξ (1 works, 0 dead),
#: the readings, their changes, the compass heading as sin θ and cos θ, and the encoders.
FAULT_AWARE_OBSERVATION = tuple(f[0] for f in observation_fields("fault-aware"))


def observation_space(kind: str, encoder_bound: float = 2.0) -> spaces.Box:
    """The observation space of ``simple`` or ``fault-aware``, its bounds taken from the
    simulator (``observation_fields``).

    Readings lie in [0, 1] (after noise and faults they are clamped to the sensor range),
    their changes in [-1, 1], ξ in {0, 1}, sin and cos in [-1, 1]. The encoder values (the
    measured wheel speeds / 50) lie in [-2, 2] with the default motor (±2 × the largest
    command / 50): faults only weaken the motors, and a measured speed beyond twice the
    command would take more than 20 standard deviations of the motion noise, so the
    simulator clips there (in practice the values stay within ±1.1).
    """
    e = float(encoder_bound)
    fields = observation_fields(kind)  # ValueError for an unknown kind
    low = [-e if enc else lo for _, lo, _, enc in fields]
    high = [e if enc else hi for _, _, hi, enc in fields]
    return spaces.Box(np.array(low, dtype=np.float64), np.array(high, dtype=np.float64), dtype=np.float64)


def fault_tolerant_observation_space(encoder_bound: float = 2.0) -> spaces.Box:
    """The observation of the fault-tolerant step (``step="fault-tolerant"``): the three
    readings of the perception moves, each the 13 values of ``fault-aware``."""
    one = observation_space("fault-aware", encoder_bound)
    return spaces.Box(np.tile(one.low, 3), np.tile(one.high, 3), dtype=np.float64)


def action_space(step: str = "wheels") -> spaces.Box:
    """Wheel speeds in [-1, 1]; each becomes round(50 a) motor units.

    ``wheels``: (left, right), held for one 4 s policy step (the simple policy's output
    mapping). ``fault-tolerant``: 8 values, the movement (left, right) held for 4 s, then
    the next step's three perception moves (left, right) of 1 s each.
    """
    return spaces.Box(-1.0, 1.0, shape=(8 if step == "fault-tolerant" else 2,), dtype=np.float64)


class _BoundedBox(spaces.Box):
    """A ``Box`` bounded on every side whose ``sample()`` skips the per-call masks of
    ``Box.sample``: the same draws from ``np_random`` and the same values (tested), in a
    fraction of the time for a batch of actions."""

    def __init__(self, low: np.ndarray, high: np.ndarray, dtype: type = np.float64):
        super().__init__(low, high, dtype=dtype)
        if not (self.dtype.kind == "f" and self.is_bounded("both")):
            raise ValueError("_BoundedBox: expected a float Box bounded on every side")
        low, high = self.low.reshape(-1).copy(), self.high.reshape(-1).copy()
        # Equal bounds everywhere (the action spaces): scalar bounds draw the same values
        # as the arrays, without numpy broadcasting them.
        self._low: Any = float(low[0]) if (low == low[0]).all() else low
        self._high: Any = float(high[0]) if (high == high[0]).all() else high
        self._size = low.shape

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        if mask is not None or probability is not None:
            return super().sample(mask, probability)
        values = self.np_random.uniform(low=self._low, high=self._high, size=self._size)
        return values.reshape(self.shape).astype(self.dtype)


def batched_action_space(single: spaces.Box, n: int) -> spaces.Box:
    """The action space of a batch of ``n`` environments (as ``batch_space``), with the fast
    ``sample()`` of :class:`_BoundedBox`."""
    low = np.broadcast_to(single.low, (n,) + single.shape)
    high = np.broadcast_to(single.high, (n,) + single.shape)
    return _BoundedBox(np.array(low), np.array(high), dtype=single.dtype.type)
