"""A sweep of ftnav trainings (seeds × fault sets) as Ray tasks, with a results table.

Each task trains one policy with ``ftnav.train`` (the Rust trainer, one thread per task)
and evaluates it with ``ftnav.evaluate`` under the evaluation faults; the driver collects
one row per (seed, fault set) and writes ``OUT/sweep.csv``.

Locally (starts a Ray instance on this machine)::

    python python/examples/ray_sweep.py --num-cpus 2

On a Ray cluster, the same script, pointed at the cluster (every node needs ftnav
installed, e.g. ``pip install ./python`` in the cluster image, or a ``runtime_env``)::

    # on a node of the cluster
    python python/examples/ray_sweep.py --address auto
    # or from outside, through Ray Client / the jobs API
    RAY_ADDRESS=ray://HEAD:10001 python python/examples/ray_sweep.py
    ray job submit --address http://HEAD:8265 -- python ray_sweep.py --address auto

Checkpoints go to ``--out`` on the node that runs the task (give a shared file system path
to keep them in one place); the trained policies come back to the driver in the results
(``OUT/policies/``) either way.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import tempfile
from typing import Any, Dict, List, Optional, Sequence, Tuple

import ray

import ftnav


def local_runtime_env() -> Dict[str, Any]:
    """Workers of a local instance start in an empty folder: started from inside
    ``python/``, they would otherwise import the source folder ``python/ftnav/`` (which has
    no compiled module) instead of the installed package."""
    return {"working_dir": tempfile.mkdtemp(prefix="ftnav-ray-")}


@ray.remote(num_cpus=1)
def train_and_evaluate(
    seed: int,
    train_faults: List[str],
    settings: Dict[str, Any],
    eval_faults: List[str],
    eval_episodes: int,
    out_root: str,
) -> Tuple[str, Dict[str, Any], str]:
    """One cell of the sweep: train, evaluate, return a row and the policy file."""
    import ftnav  # on the worker

    name = f"seed{seed}-{'_'.join(train_faults).replace(':', '-').replace('=', '')}"
    policy = ftnav.train(
        "simple", out=os.path.join(out_root, name), seed=seed, faults=train_faults, threads=1, **settings
    )
    results = ftnav.evaluate(policy, faults=eval_faults, episodes=eval_episodes, threads=1)
    row: Dict[str, Any] = {"seed": seed, "train_faults": ",".join(train_faults)}
    for entry in results["results"]:
        row[f"survival[{entry['fault']}]"] = entry["survival_rate"]
        row[f"return[{entry['fault']}]"] = entry["mean_return"]
    return name, row, policy.to_json()


def sweep(
    seeds: List[int],
    fault_sets: List[List[str]],
    settings: Dict[str, Any],
    eval_faults: List[str],
    eval_episodes: int,
    out_root: str,
) -> List[Dict[str, Any]]:
    """Runs every (seed, fault set) as a Ray task; returns the rows in sweep order."""
    os.makedirs(os.path.join(out_root, "policies"), exist_ok=True)
    tasks = [
        train_and_evaluate.remote(seed, faults, settings, eval_faults, eval_episodes, os.path.abspath(out_root))
        for seed in seeds
        for faults in fault_sets
    ]
    rows: List[Dict[str, Any]] = []
    for name, row, policy_json in ray.get(tasks):
        path = os.path.join(out_root, "policies", f"{name}.json")
        with open(path + ".tmp", "w") as f:
            f.write(policy_json)
        os.replace(path + ".tmp", path)
        rows.append(row)
    return rows


def table(rows: List[Dict[str, Any]]) -> str:
    """The rows as CSV text."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def main(argv: Optional[Sequence[str]] = None) -> List[Dict[str, Any]]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--address", default=None, help="Ray cluster address (auto, ray://HOST:10001); default: $RAY_ADDRESS or a local instance")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of a local instance")
    p.add_argument("--seeds", default="1,2", help="training seeds, comma-separated")
    p.add_argument("--fault-sets", default="none;front,left,right", help="training fault sets, ';' between sets, ',' within one")
    p.add_argument("--eval-faults", default="none,front,left,right")
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--generations", type=int, default=100)
    p.add_argument("--fine-tune", type=int, default=0)
    p.add_argument("--population", type=int, default=16)
    p.add_argument("--episodes-per-candidate", type=int, default=8)
    p.add_argument("--validation-episodes", type=int, default=None)
    p.add_argument("--hall-of-fame", type=int, default=None)
    p.add_argument("--out", default="sweep")
    args = p.parse_args(argv)

    settings: Dict[str, Any] = {
        "generations": args.generations,
        "fine_tune": args.fine_tune,
        "population": args.population,
        "episodes_per_candidate": args.episodes_per_candidate,
        "restarts": 0,
    }
    if args.validation_episodes is not None:
        settings["validation_episodes"] = args.validation_episodes
    if args.hall_of_fame is not None:
        settings["hall_of_fame"] = args.hall_of_fame
    if not ray.is_initialized():
        if args.address is not None or os.environ.get("RAY_ADDRESS"):
            ray.init(address=args.address)
        else:
            ray.init(num_cpus=args.num_cpus, include_dashboard=False, runtime_env=local_runtime_env())
    seeds = [int(s) for s in args.seeds.split(",")]
    fault_sets = [s.split(",") for s in args.fault_sets.split(";")]
    rows = sweep(seeds, fault_sets, settings, args.eval_faults.split(","), args.eval_episodes, args.out)
    text = table(rows)
    path = os.path.join(args.out, "sweep.csv")
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    print(text, end="")
    print(f"wrote {path}")
    return rows


if __name__ == "__main__":
    main()
