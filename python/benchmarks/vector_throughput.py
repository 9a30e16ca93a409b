"""Env steps per second of the batched vector env beside the simulator's own speed, in one
run.

Measured, interleaved (every repetition measures every row once; the table gives medians):

- ``rust reference``: ``ftnav bench``'s reference workload (policy steps/s of full-length
  episodes of a fixed command, a fresh maze each), in Rust, one thread;
- ``rust random``: the vector env's own loop in Rust with random actions drawn in Rust, at
  the largest N (the same workload as the Python rows below without the interpreter);
- ``make_vec``: ``gymnasium.make_vec("ftnav/Maze-v0", num_envs=N, num_threads=1)`` with
  random actions (``envs.action_space.sample()`` every step), N = 1, 64, 1024;
- ``sync``: Gymnasium's ``SyncVectorEnv`` over ``ftnav.MazeEnv``, same actions;
- ``make_vec policy=simple``: the shipped simple policy stepping the vector env in Rust;
- ``make_vec num_threads=2``: two worker threads on two cores.

Single-threaded rows run pinned to one core (``--core``, default 0; the two-thread row on
that core and the next), and their rate is per CPU second of this process (per wall-clock
second also given: lower when other processes share the core). The two-thread row's
wall-clock rate over the one-thread row's is the speed-up on two cores, which needs both
cores free; its rate per CPU second (of both threads) over the one-thread row's is the
parallel efficiency, which other processes on the cores do not change: near 1 means the
threads add no work, so two free cores step about twice as fast.

    python python/benchmarks/vector_throughput.py --repeats 5 --json out.json
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import gymnasium
import numpy as np
from gymnasium.vector import SyncVectorEnv

import ftnav
from ftnav import _ftnav


def measure(envs: Any, seconds: float, policy: bool = False) -> Tuple[float, float]:
    """(env steps per CPU second, per wall second) over at least `seconds` of CPU time."""
    envs.reset(seed=0)
    envs.action_space.seed(0)
    steps = 0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    while True:
        for _ in range(8):
            envs.step(None if policy else envs.action_space.sample())
        steps += 8 * envs.num_envs
        if time.process_time() - cpu0 >= seconds:
            break
    cpu = time.process_time() - cpu0
    wall = time.perf_counter() - wall0
    return steps / cpu, steps / wall


def measure_rust(run: Callable[[], Tuple[int, float]]) -> Tuple[float, float]:
    """(steps per CPU second, per wall second) of a Rust measurement on this thread."""
    cpu0 = time.process_time()
    steps, wall = run()
    return steps / (time.process_time() - cpu0), steps / wall


def pin(cores: List[int]) -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, set(cores))


def main(argv: Optional[Sequence[str]] = None) -> List[Dict[str, Any]]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1,64,1024")
    p.add_argument("--sync-sizes", default="1,64", help="sizes also measured with SyncVectorEnv")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seconds", type=float, default=1.0, help="CPU seconds per run")
    p.add_argument("--core", type=int, default=0, help="the core single-threaded runs are pinned to")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    sync_sizes = [int(s) for s in args.sync_sizes.split(",") if s]
    big = max(sizes)
    # Every core of the machine, not only those this process may run on now: started
    # under `taskset -c 0`, the two-thread row still gets a second core.
    cores = list(range(os.cpu_count() or 1))
    two = [args.core] + [c for c in cores if c != args.core][:1]

    pin(two)  # the worker threads of the two-thread env are created on two cores
    threaded = gymnasium.make_vec("ftnav/Maze-v0", num_envs=big, num_threads=2)
    pin([args.core])
    rows: Dict[str, Callable[[], Tuple[float, float]]] = {}
    s = args.seconds

    def reference() -> Tuple[int, float]:
        return _ftnav.bench_reference(s)

    def random_batch() -> Tuple[int, float]:
        return _ftnav.bench_random_batch(big, s, 0)

    rows["rust reference (policy steps)"] = lambda: measure_rust(reference)
    rows[f"rust random, N={big}"] = lambda: measure_rust(random_batch)
    for n in sizes:
        envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=n, num_threads=1)
        rows[f"make_vec, N={n}"] = functools.partial(measure, envs, s)
        if n in sync_sizes:
            sync = SyncVectorEnv([lambda: ftnav.MazeEnv() for _ in range(n)])
            rows[f"sync, N={n}"] = functools.partial(measure, sync, s)
    with_policy = gymnasium.make_vec("ftnav/Maze-v0", num_envs=big, num_threads=1, policy="simple")
    rows[f"make_vec policy=simple, N={big}"] = lambda: measure(with_policy, s, policy=True)
    rows[f"make_vec num_threads=2, N={big}"] = lambda: measure(threaded, s)

    load = [os.getloadavg()[0]] if hasattr(os, "getloadavg") else []
    runs: Dict[str, List[Tuple[float, float]]] = {k: [] for k in rows}
    for r in range(args.repeats):
        for name, run in rows.items():
            runs[name].append(run())
        print(f"repetition {r + 1}/{args.repeats} done", flush=True)

    if load:
        load.append(os.getloadavg()[0])
        print(f"load average (1 min) at the start and the end: {load[0]:.2f}, {load[1]:.2f} on {os.cpu_count()} cores")
    med = {k: statistics.median(c for c, _ in v) for k, v in runs.items()}
    wall = {k: statistics.median(w for _, w in v) for k, v in runs.items()}
    ref = med["rust reference (policy steps)"]
    print()
    rand = med[f"rust random, N={big}"]
    print("| row | env steps/CPU-s | steps/wall-s | vs rust reference | vs rust random |")
    print("|---|---:|---:|---:|---:|")
    for k in rows:
        print(f"| {k} | {med[k]:,.0f} | {wall[k]:,.0f} | {med[k] / ref:.0%} | {med[k] / rand:.0%} |")
    print()
    pairs = {}
    for n in sync_sizes:
        ratios = [a[0] / b[0] for a, b in zip(runs[f"make_vec, N={n}"], runs[f"sync, N={n}"])]
        pairs[f"make_vec / sync, N={n}"] = statistics.median(ratios)
    pairs[f"make_vec / rust random, N={big}"] = statistics.median(
        a[0] / b[0] for a, b in zip(runs[f"make_vec, N={big}"], runs[f"rust random, N={big}"])
    )
    pairs[f"make_vec / rust reference, N={big}"] = statistics.median(
        a[0] / b[0] for a, b in zip(runs[f"make_vec, N={big}"], runs["rust reference (policy steps)"])
    )
    two_runs = runs[f"make_vec num_threads=2, N={big}"]
    pairs[f"2 threads / 1 thread (wall clock: speed-up), N={big}"] = statistics.median(
        a[1] / b[1] for a, b in zip(two_runs, runs[f"make_vec, N={big}"])
    )
    pairs[f"2 threads / 1 thread (per CPU second: parallel efficiency), N={big}"] = statistics.median(
        a[0] / b[0] for a, b in zip(two_runs, runs[f"make_vec, N={big}"])
    )
    pairs[f"make_vec policy=simple / rust reference, N={big}"] = statistics.median(
        a[0] / b[0] for a, b in zip(runs[f"make_vec policy=simple, N={big}"], runs["rust reference (policy steps)"])
    )
    for k, v in pairs.items():
        print(f"{k}: {v:.2f}× (median of paired runs)")
    out = [{"row": k, "steps_per_cpu_s": med[k], "steps_per_wall_s": wall[k], "runs": runs[k]} for k in rows]
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {"numpy": np.__version__, "gymnasium": gymnasium.__version__, "load": load, "rows": out, "ratios": pairs},
                f,
                indent=1,
            )
    return out


if __name__ == "__main__":
    main()
