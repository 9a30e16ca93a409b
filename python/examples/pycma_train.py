"""Train the simple policy's 1,122 weights with pycma's ask/tell over ftnav's vector env.

Every generation evaluates the whole population in one batched vector env of
``popsize × episodes`` environments stepped inside Rust: environment ``c · episodes + e``
runs candidate ``c`` on episode ``e``, and all candidates meet the same episode seeds in a
generation (common random numbers). The network is the simple policy's (8 → 32 → 16 →
16 → 2, tanh, linear outputs), evaluated for all environments at once with numpy, in the
weight layout of ``policy.json``, so the result is a ftnav policy:
``ftnav.policy_from_weights("simple", weights)``.

    python python/examples/pycma_train.py --generations 50 --out policy.json
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from typing import Any, Dict, List, Optional, Sequence, Tuple

import cma  # type: ignore[import-untyped]  # pycma ships no type information
import gymnasium
import numpy as np

import ftnav

LAYERS = (8, 32, 16, 16, 2)

Layers = List[Tuple[np.ndarray, np.ndarray]]


def unpack(weights: np.ndarray) -> Layers:
    """(C, P) flat weights → per layer (W: C × out × in, b: C × out)."""
    layers: Layers = []
    offset = 0
    for n_in, n_out in zip(LAYERS[:-1], LAYERS[1:]):
        w = weights[:, offset : offset + n_in * n_out].reshape(-1, n_out, n_in)
        offset += n_in * n_out
        b = weights[:, offset : offset + n_out]
        offset += n_out
        layers.append((w, b))
    assert offset == weights.shape[1]
    return layers


def forward(layers: Layers, obs: np.ndarray) -> np.ndarray:
    """obs: C × E × 8 → actions C × E × 2 (the network's outputs; the env maps a to
    round(50 a) motor units exactly as the simple policy does)."""
    x = obs
    for k, (w, b) in enumerate(layers):
        x = np.einsum("cei,coi->ceo", x, w) + b[:, None, :]
        if k < len(layers) - 1:
            x = np.tanh(x)
    return x


def episode_returns(envs: Any, weights: np.ndarray, episodes: int, seed: int) -> np.ndarray:
    """Mean episode return of each candidate (rows of ``weights``) over ``episodes``
    episodes with seeds ``seed … seed + episodes − 1``."""
    c = weights.shape[0]
    assert envs.num_envs == c * episodes
    layers = unpack(weights)
    obs, _ = envs.reset(seed=[seed + e for _ in range(c) for e in range(episodes)])
    total = np.zeros(envs.num_envs)
    running = np.ones(envs.num_envs, dtype=bool)
    while running.any():
        actions = forward(layers, obs.reshape(c, episodes, -1)).reshape(-1, 2)
        obs, reward, terminated, truncated, _ = envs.step(actions)
        total += np.where(running, reward, 0.0)
        running &= ~(terminated | truncated)
    means: np.ndarray = total.reshape(c, episodes).mean(axis=1)
    return means


def train(
    generations: int = 20,
    popsize: int = 16,
    episodes: int = 8,
    sigma: float = 0.1,
    seed: int = 1,
    eval_episodes: int = 32,
    num_threads: Optional[int] = None,
    verbose: bool = True,
) -> Dict[str, Any]:
    """Runs sep-CMA-ES (pycma with a diagonal covariance) and returns a dict with the
    final mean's weights and its return before and after training on ``eval_episodes``
    held-out episodes."""
    dim = len(ftnav.load_policy("simple").weights or [])
    rng = np.random.default_rng(seed)
    # The trainer's fan-in scaling of the initial search: 1/sqrt(inputs) per layer.
    x0 = np.concatenate(
        [rng.normal(0, 1 / np.sqrt(n_in), n_in * n_out + n_out) for n_in, n_out in zip(LAYERS[:-1], LAYERS[1:])]
    )
    assert x0.size == dim
    es = cma.CMAEvolutionStrategy(x0, sigma, {"popsize": popsize, "seed": seed, "CMA_diagonal": True, "verbose": -9})
    train_envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=popsize * episodes, num_threads=num_threads)
    eval_envs = gymnasium.make_vec("ftnav/Maze-v0", num_envs=eval_episodes, num_threads=num_threads)
    eval_seed = 10**9  # held-out episode seeds, never used in training
    initial = float(episode_returns(eval_envs, x0[None, :], eval_episodes, eval_seed)[0])
    history: List[Dict[str, Any]] = []
    for g in range(generations):
        candidates = np.array(es.ask())
        returns = episode_returns(train_envs, candidates, episodes, seed=1000 * (seed + 1) + g * episodes)
        es.tell(list(candidates), list(-returns))
        history.append({"generation": g + 1, "best": float(returns.max()), "mean": float(returns.mean())})
        if verbose:
            print(f"generation {g + 1:4d}  best {returns.max():7.1f}  mean {returns.mean():7.1f}  sigma {es.sigma:.4f}")
    mean = np.asarray(es.mean)
    final = float(episode_returns(eval_envs, mean[None, :], eval_episodes, eval_seed)[0])
    return {"weights": mean, "initial_return": initial, "final_return": final, "history": history}


def main(argv: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--generations", type=int, default=20)
    p.add_argument("--popsize", type=int, default=16)
    p.add_argument("--episodes", type=int, default=8, help="episodes per candidate")
    p.add_argument("--sigma", type=float, default=0.1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=None, help="threads of the vector env (default: all cores)")
    p.add_argument("--out", default=None, help="write the trained policy file here")
    args = p.parse_args(argv)
    result = train(args.generations, args.popsize, args.episodes, args.sigma, args.seed, num_threads=args.threads)
    print(f"held-out mean return of the search mean: {result['initial_return']:.1f} → {result['final_return']:.1f}")
    if args.out:
        policy = ftnav.policy_from_weights("simple", result["weights"])
        folder = os.path.dirname(os.path.abspath(args.out))
        with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, suffix=".tmp") as f:
            f.write(policy.to_json())
        os.replace(f.name, args.out)
        print(f"wrote {args.out}; evaluate it with: ftnav eval --policy {args.out}")
    return result


if __name__ == "__main__":
    main()
