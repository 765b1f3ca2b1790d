"""Update and evaluation speed in AntMaze, Adroit and Kitchen, against Hopper's in the same run.

- **Updates/s** of IQL and of VACO's bi-level step (1 seed, batch 256, 256 hidden units,
  `benchmarks.throughput`'s synthetic data) at each domain's observation and action sizes,
  and at Hopper's (11, 3), interleaved over ``--reps`` passes; medians.
- **Evaluation**: the paper's protocol per domain (100 AntMaze episodes of up to 700 steps in
  UMaze, 10 Adroit episodes, 10 Kitchen episodes of up to 280 steps) with an untrained
  policy (which rarely ends an episode early, so every step is run), split into the time
  the environments alone take (the same number of steps with random actions) and the rest
  (policy calls and bookkeeping); and a second evaluation right after, which reuses the
  first one's environments as a training run's later evaluations do (`vaco.evaluate.EnvPool`).

The environments come from port datasets recorded first (`vaco.recording.ports`), so the
evaluation env is exactly the one a run would build. Needs the robotics and minari extras.

    python -m benchmarks.domains             # a few minutes on 2 CPU cores
    python -m benchmarks.domains --tiny      # seconds: IQL only, Hopper and Pen (the test suite)
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

import jax
import numpy as np

from benchmarks.common import write_result
from benchmarks.throughput import Case
from vaco.loop.run import Run, RunConfig
from vaco.provenance import machine_id
from vaco.recording.ports import minari_directory, record_port

TASKS = {
    # task: (port task, obs, act, episode steps of the recording)
    "hopper (reference)": (None, 11, 3, 0),
    "antmaze-umaze": ("antmaze-umaze", 29, 8, 700),
    "pen": ("pen", 45, 24, 100),
    "door": ("door", 39, 28, 200),
    "hammer": ("hammer", 46, 26, 200),
    "relocate": ("relocate", 39, 30, 200),
    "kitchen-mixed": ("kitchen-mixed", 59, 9, 280),
}
UPDATES = [("iql", "iql", {}, 0), ("vaco bi-level", "vaco", {"hypergradient": "autodiff"}, 1)]


def update_speeds(
    tasks: dict[str, Any], updates: list[Any], reps: int, chunk: int
) -> list[dict[str, Any]]:
    """Each (task, update) compiled once, then ``reps`` passes over all of them."""
    cases = {
        (task, label): Case(algo, overrides, phase, 1, chunk, (obs, act))
        for task, (_, obs, act, _) in tasks.items()
        for label, algo, overrides, phase in updates
    }
    samples: dict[tuple[str, str], list[float]] = {key: [] for key in cases}
    for _ in range(reps):
        for key, case in cases.items():
            samples[key].append(chunk / case.timed())
    rows = []
    for (task, label), values in samples.items():
        obs, act = tasks[task][1], tasks[task][2]
        rows.append({"task": task, "update": label, "obs": obs, "act": act,
                     "updates_per_s": float(np.median(values)), "passes": values})  # fmt: skip
    return rows


def eval_speed(task: str, port: str, steps: int, episodes: int | None) -> dict[str, Any]:
    dataset_id = f"bench/{task}/random-v0"
    record_port(port, dataset_id, 2, steps, seed=0)
    run = Run(RunConfig(algo="bc", dataset=dataset_id, seeds=(0,)))
    n = episodes or run.eval_episodes
    state = run.initial_carry().state
    run.evaluate(state, 1)  # compile the policy
    run.close_envs()
    t0 = time.perf_counter()
    done = run.evaluate(state, n)  # makes the environments
    total = time.perf_counter() - t0
    t0 = time.perf_counter()
    run.evaluate(state, n)  # reuses them, as a training run's later evaluations do
    reused = time.perf_counter() - t0
    run.close_envs()
    assert done is not None and run.eval_env is not None
    env_steps = _env_steps_time(run, n)
    return {
        "task": task,
        "env_id": run.eval_env.id,
        "episodes": n,
        "env_steps": env_steps["steps"],
        "seconds": total,
        "seconds_reusing_envs": reused,
        "env_seconds": env_steps["seconds"],
        "env_steps_per_s": env_steps["steps"] / env_steps["seconds"],
        "other_seconds": total - env_steps["seconds"],
        "success_mean": None if done.success is None else float(done.success.mean()),
    }


def _env_steps_time(run: Run, episodes: int) -> dict[str, float]:
    """The environments alone: ``episodes`` episodes of random actions, run to their end."""
    assert run.eval_env is not None
    envs = [run.eval_env.make() for _ in range(episodes)]
    rng = np.random.default_rng(0)
    steps = 0
    t0 = time.perf_counter()
    for k, env in enumerate(envs):
        env.reset(seed=k)
        low, high = env.action_space.low, env.action_space.high
        while True:
            _, _, terminated, truncated, _ = env.step(rng.uniform(low, high).astype(np.float32))
            steps += 1
            if terminated or truncated:
                break
    return {"steps": steps, "seconds": time.perf_counter() - t0}


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tiny", action="store_true", help="seconds, not minutes")
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--out", default=None, help="result file (default benchmarks/results/)")
    args = parser.parse_args(argv)
    tasks, updates, chunk, episodes = TASKS, UPDATES, 200, None
    if args.tiny:
        keep = ("hopper (reference)", "pen")
        tasks = {k: (v[0], v[1], v[2], 20) for k, v in TASKS.items() if k in keep}
        updates, args.reps, chunk, episodes = UPDATES[:1], 1, 10, 2
    rows = update_speeds(tasks, updates, args.reps, chunk)
    hopper = {r["update"]: r["updates_per_s"] for r in rows if r["task"] == "hopper (reference)"}
    for r in rows:
        r["ratio_to_hopper"] = r["updates_per_s"] / hopper[r["update"]]
        print(f"{r['task']:<20} {r['update']:<14} obs {r['obs']:>2} act {r['act']:>2}: "
              f"{r['updates_per_s']:7.1f} upd/s ({r['ratio_to_hopper']:.2f} of Hopper's)")  # fmt: skip
    evals = []
    with tempfile.TemporaryDirectory() as root, minari_directory(root):
        for task, (port, _, _, steps) in tasks.items():
            if port is None:
                continue
            e = eval_speed(task, port, steps, episodes)
            evals.append(e)
            print(f"{task:<20} {e['episodes']:>3} episodes, {e['env_steps']} steps: "
                  f"{e['seconds']:.2f} s ({e['env_seconds']:.2f} s in the envs, "
                  f"{e['env_steps_per_s']:.0f} steps/s); reusing the envs "
                  f"{e['seconds_reusing_envs']:.2f} s", flush=True)  # fmt: skip
    report = {
        "backend": jax.default_backend(),
        "tiny": args.tiny,
        "reps": args.reps,
        "updates": rows,
        "evaluation": evals,
    }
    return write_result(f"domains-{machine_id()}", report, args.out)


if __name__ == "__main__":
    main()
