"""Turning the Python forms of configuration arguments into the native module's."""

from __future__ import annotations

import json
import os
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np

ConfigArg = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]


def config_args(config: ConfigArg) -> Tuple[Optional[str], Optional[str]]:
    """Returns (TOML path, JSON text) for a config given as a path, a dict or None."""
    if config is None:
        return None, None
    if isinstance(config, (str, os.PathLike)):
        return os.fspath(config), None
    if isinstance(config, Mapping):
        try:
            return None, json.dumps(config)
        except (TypeError, ValueError) as e:
            raise ValueError(f"config: the dict cannot be read as a simulator configuration: {e}") from None
    raise TypeError(
        f"config: expected a TOML file path or a dict of simulator settings, got {type(config).__name__}"
    )


def world_arg(world: Union[None, str, "os.PathLike[str]"]) -> Optional[str]:
    """The world kind (`maze`, `arena`, `arena-obstacle`) or a map file path."""
    if world is None:
        return None
    if isinstance(world, (str, os.PathLike)):
        return os.fspath(world)
    raise TypeError(f"world: expected a world kind or a map file path, got {type(world).__name__}")


@overload
def seed_arg(value: None, name: str) -> None: ...
@overload
def seed_arg(value: int, name: str) -> int: ...
@overload
def seed_arg(value: Any, name: str) -> Optional[int]: ...
def seed_arg(value: Any, name: str) -> Optional[int]:
    """A non-negative 64-bit integer or None."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int,)) and not hasattr(value, "__index__"):
        raise TypeError(f"{name}: expected a non-negative integer, got {value!r}")
    v = int(value)
    if not 0 <= v < 2**64:
        raise ValueError(f"{name}: expected a non-negative integer below 2**64, got {v}")
    return v


def fault_list(fault: Union[str, Sequence[str]], name: str = "fault") -> List[str]:
    """A fault spec or a list of them, as a list of strings."""
    if isinstance(fault, str):
        return [fault]
    try:
        items = list(fault)
    except TypeError:
        raise TypeError(f"{name}: expected a fault spec string or a list of them, got {fault!r}") from None
    for f in items:
        if not isinstance(f, str):
            raise TypeError(f"{name}: expected fault spec strings, got {f!r}")
    return items


FaultsArg = Union[str, Sequence[Union[str, Tuple[str, float]]], Mapping[str, float]]


def faults_arg(faults: Any, name: str = "faults") -> Optional[List[Tuple[str, float]]]:
    """Per-episode fault sampling as (scenario, weight) pairs, or None.

    ``"all"`` is the paper's seven masks with equal weights; a list holds scenario names
    (weight 1 each) or ``(name, weight)`` pairs; a dict maps names to weights.
    """
    if faults is None:
        return None
    if isinstance(faults, str):
        return [(f.strip(), 1.0) for f in faults.split(",")]
    items: List[Any]
    if isinstance(faults, Mapping):
        items = list(faults.items())
    else:
        try:
            items = list(faults)
        except TypeError:
            raise TypeError(
                f"{name}: expected \"all\", a list of fault scenarios or (scenario, weight) pairs, or a dict of weights, got {faults!r}"
            ) from None
    out: List[Tuple[str, float]] = []
    for item in items:
        if isinstance(item, str):
            out.append((item, 1.0))
            continue
        try:
            scenario, weight = item
        except (TypeError, ValueError):
            raise TypeError(f"{name}: expected a scenario name or a (scenario, weight) pair, got {item!r}") from None
        if not isinstance(scenario, str):
            raise TypeError(f"{name}: expected a scenario name, got {scenario!r}")
        out.append((scenario, number_arg(weight, name)))
    return out


def number_arg(value: Any, name: str) -> float:
    """A real number (not a string, not a bool)."""
    if isinstance(value, (bool, str, bytes)) or not isinstance(value, (int, float)) and not hasattr(value, "__float__"):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    return float(value)


def float_array(value: Any, name: str) -> "np.ndarray":
    """``value`` as a float64 array; a value numpy cannot read as numbers names ``name``."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name}: expected numbers, got {value!r}")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}: expected numbers, got {value!r} ({e})") from None


def positive_int(value: Any, name: str, allow_none: bool = False) -> Optional[int]:
    """A positive integer (or None when allowed)."""
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected a positive integer{' or None' if allow_none else ''}, got {value!r}")
    return int(value)
