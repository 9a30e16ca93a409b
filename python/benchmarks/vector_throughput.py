"""Env steps per second of ``gymnasium.make_vec("ftnav/Maze-v0", num_envs=N)`` (the Rust
vector env, one worker thread) against Gymnasium's ``SyncVectorEnv`` over the same
environment class, with random actions (``envs.action_space.sample()`` every step, in both
timings), for N = 1, 64, 1024.

Runs are interleaved (every repetition measures every (N, implementation) once) and the
table gives medians. Each run counts env steps over at least ``--seconds`` of this
process's CPU time; the rate is quoted per CPU second (one core: the process runs one
thread) and per wall-clock second (lower when other processes share the cores).

    python python/benchmarks/vector_throughput.py --repeats 5 --json out.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium
import numpy as np
from gymnasium.vector import SyncVectorEnv

import ftnav


def make(kind: str, n: int):
    if kind == "ftnav":
        return gymnasium.make_vec("ftnav/Maze-v0", num_envs=n, num_threads=1)
    return SyncVectorEnv([lambda: ftnav.MazeEnv() for _ in range(n)])


def measure(envs, seconds: float):
    envs.reset(seed=0)
    envs.action_space.seed(0)
    steps = 0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    while True:
        for _ in range(8):
            envs.step(envs.action_space.sample())
        steps += 8 * envs.num_envs
        cpu = time.process_time() - cpu0
        if cpu >= seconds:
            break
    wall = time.perf_counter() - wall0
    return steps / cpu, steps / wall


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1,64,1024")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seconds", type=float, default=1.0, help="CPU seconds per run")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    kinds = ("ftnav", "sync")
    envs = {(k, n): make(k, n) for n in sizes for k in kinds}
    runs = {key: [] for key in envs}
    for r in range(args.repeats):
        for n in sizes:
            for k in kinds:
                runs[(k, n)].append(measure(envs[(k, n)], args.seconds))
        print(f"repetition {r + 1}/{args.repeats} done", flush=True)
    rows = []
    for n in sizes:
        f_cpu = statistics.median(c for c, _ in runs[("ftnav", n)])
        s_cpu = statistics.median(c for c, _ in runs[("sync", n)])
        f_wall = statistics.median(w for _, w in runs[("ftnav", n)])
        s_wall = statistics.median(w for _, w in runs[("sync", n)])
        ratios = [a[0] / b[0] for a, b in zip(runs[("ftnav", n)], runs[("sync", n)])]
        rows.append(
            {
                "num_envs": n,
                "ftnav_steps_per_cpu_s": f_cpu,
                "sync_steps_per_cpu_s": s_cpu,
                "speedup_median_of_pairs": statistics.median(ratios),
                "ftnav_steps_per_wall_s": f_wall,
                "sync_steps_per_wall_s": s_wall,
                "runs_cpu": {"ftnav": [c for c, _ in runs[("ftnav", n)]], "sync": [c for c, _ in runs[("sync", n)]]},
            }
        )
    print("| N | make_vec (ftnav), steps/CPU-s | SyncVectorEnv, steps/CPU-s | ratio | make_vec, steps/wall-s | SyncVectorEnv, steps/wall-s |")
    print("|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['num_envs']} | {r['ftnav_steps_per_cpu_s']:,.0f} | {r['sync_steps_per_cpu_s']:,.0f} | "
            f"{r['speedup_median_of_pairs']:.0f}× | {r['ftnav_steps_per_wall_s']:,.0f} | {r['sync_steps_per_wall_s']:,.0f} |"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"numpy": np.__version__, "gymnasium": gymnasium.__version__, "rows": rows}, f, indent=1)
    return rows


if __name__ == "__main__":
    main()
