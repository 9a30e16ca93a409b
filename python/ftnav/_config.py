"""Turning the Python forms of configuration arguments into the native module's."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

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


def fault_list(fault: Union[str, Sequence[str]], name: str = "fault") -> list:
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
