"""Batched MuJoCo stepping for evaluation, measured before building it.

Evaluation steps every environment once per policy call, and on Hopper most of its time is
the environments' own stepping (`benchmarks/throughput.py`). This times 10 Hopper-v5
environments for ``--steps`` steps of the same random actions, four ways:

- ``gymnasium``: each environment's own ``step`` (what `vaco.evaluate` does);
- ``mj_step``: the bare physics of the same steps (``frame_skip`` substeps), one environment
  after the other;
- ``rollout, N threads``: all environments' physics in one ``mujoco.rollout`` call per step,
  on N threads (what batched stepping would use).

It also reports how far the rollout's states drift from stepping the same ``MjData`` one
after the other: ``rollout`` starts each call from the stored state, without the solver's
warm start, so its trajectories are not the ones Gymnasium produces. Passes are
interleaved; medians.

    python -m benchmarks.physics          # writes benchmarks/results/physics-<machine>.json
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
from mujoco import rollout

from benchmarks.common import write_result
from vaco.provenance import machine_id

ENV, N_ENVS = "Hopper-v5", 10
STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _envs(n: int) -> list:
    envs = [gym.make(ENV, terminate_when_unhealthy=False) for _ in range(n)]
    for k, env in enumerate(envs):
        env.reset(seed=k)
    return envs


def _initial_states(envs: list) -> np.ndarray:
    model = envs[0].unwrapped.model
    states = np.zeros((len(envs), mujoco.mj_stateSize(model, STATE)))
    for row, env in zip(states, envs, strict=True):
        mujoco.mj_getState(model, env.unwrapped.data, row, STATE)
    return states


def gymnasium_steps(actions: np.ndarray) -> float:
    envs = _envs(actions.shape[1])
    t0 = time.perf_counter()
    for step in actions:
        for env, a in zip(envs, step, strict=True):
            env.step(a)
    return time.perf_counter() - t0


def sequential_physics(actions: np.ndarray, states: list[np.ndarray] | None = None) -> float:
    """The bare physics, one ``MjData`` after the other; appends (qpos, qvel) per step to
    ``states`` when given."""
    envs = _envs(actions.shape[1])
    model, frame_skip = envs[0].unwrapped.model, envs[0].unwrapped.frame_skip
    datas = [env.unwrapped.data for env in envs]
    t0 = time.perf_counter()
    for step in actions:
        for data, a in zip(datas, step, strict=True):
            data.ctrl[:] = a
            mujoco.mj_step(model, data, nstep=frame_skip)
        if states is not None:
            states.append(np.stack([np.concatenate([d.qpos, d.qvel]) for d in datas]))
    return time.perf_counter() - t0


def rollout_physics(
    actions: np.ndarray, nthread: int, states: list[np.ndarray] | None = None
) -> float:
    """All environments' physics in one ``mujoco.rollout`` call per step."""
    envs = _envs(actions.shape[1])
    model, frame_skip = envs[0].unwrapped.model, envs[0].unwrapped.frame_skip
    current = _initial_states(envs)
    pool = [mujoco.MjData(model) for _ in range(nthread)]
    nq, nv = model.nq, model.nv
    with rollout.Rollout(nthread=nthread) as runner:
        t0 = time.perf_counter()
        for step in actions:
            control = np.repeat(step[:, None, :], frame_skip, axis=1)
            out, _ = runner.rollout(model, pool, current, control, nstep=frame_skip)
            current = out[:, -1, :]
            if states is not None:
                states.append(current[:, 1 : 1 + nq + nv].copy())
        return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--passes", type=int, default=5)
    parser.add_argument("--out", default=None, help="results file (default: benchmarks/results)")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (args.steps, N_ENVS, 3))
    ways: dict[str, Callable[[], float]] = {
        "gymnasium": lambda: gymnasium_steps(actions),
        "mj_step": lambda: sequential_physics(actions),
        "rollout, 1 thread": lambda: rollout_physics(actions, 1),
        "rollout, 2 threads": lambda: rollout_physics(actions, 2),
    }
    times: dict[str, list[float]] = {name: [] for name in ways}
    for _ in range(args.passes):
        for name, way in ways.items():
            times[name].append(way())
    seconds = {name: float(np.median(t)) for name, t in times.items()}
    sequential: list[np.ndarray] = []
    batched: list[np.ndarray] = []
    sequential_physics(actions, sequential)
    rollout_physics(actions, 2, batched)
    gap = np.abs(np.stack(batched) - np.stack(sequential)).max(axis=(1, 2))
    checkpoints = sorted({s for s in (1, 10, 100, args.steps) if s <= args.steps})
    drift = {str(s): float(gap[s - 1]) for s in checkpoints}
    for name, value in seconds.items():
        print(f"{name:<20} {value:.3f} s ({value / seconds['gymnasium']:.2f}x gymnasium's)")
    print("rollout's largest |state - sequential| after steps " + str(drift))
    report = {
        "env": ENV,
        "envs": N_ENVS,
        "steps": args.steps,
        "passes": args.passes,
        "seconds": seconds,
        "samples": times,
        "max_state_drift_after_step": drift,
    }
    return write_result(f"physics-{machine_id()}", report, args.out)


if __name__ == "__main__":
    main()
