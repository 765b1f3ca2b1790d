"""Batched evaluation: many environments stepped together, one policy call per step for all
of them (and for every seed at once).

Environment seeds are deterministic and never shared: episode ``k`` of training seed ``s``
resets with ``vaco.seeding.reset_seed(Stream.EVAL_RESET, s, k)``. The projectile toy is
evaluated as the paper does, at evenly spaced heights.

An `EvalEnv` names the environment with its keyword arguments (a Minari dataset's stored
evaluation spec, or ``--env``), the order in which dict observations are flattened, and the
success metric of its domain (`vaco.data.domains`). AntMaze, Adroit and Kitchen come from
gymnasium-robotics, the ``vaco[robotics]`` extra.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from threadpoolctl import threadpool_limits

import vaco.envs  # noqa: F401  (registers vaco's environments)
from vaco.envs import projectile
from vaco.envs.make import EvalEnv, SuccessMetric
from vaco.seeding import Stream, reset_seed


@dataclass(frozen=True)
class EvalRecord:
    """One evaluation of every seed, as a run keeps it (`vaco.loop.run.Progress.evals`,
    which every checkpoint stores)."""

    step: int
    """The global step it was made at (-1: a re-evaluation of a finished run)."""
    returns: list[list[float]]
    """Per seed, per episode: the return."""
    success: list[list[float]] | None = None
    """Per seed, per episode: the success metric, where the domain has one."""

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"step": self.step, "returns": self.returns}
        if self.success is not None:
            data["success"] = self.success
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EvalRecord:
        return cls(int(data["step"]), data["returns"], data.get("success"))


class Episodes(NamedTuple):
    """Per seed and episode: the return, the success metric (None when the env has none):
    1/0 for a goal reached at any step, or the number of tasks completed, and the number of
    steps the episode lasted (an early termination shows as a short one)."""

    returns: np.ndarray
    success: np.ndarray | None
    lengths: np.ndarray

    def record(self, step: int) -> EvalRecord:
        """The evaluation as a run keeps it."""
        success = None if self.success is None else self.success.tolist()
        return EvalRecord(step, self.returns.tolist(), success)


class EnvPool:
    """Environments kept between evaluations, so that a run makes each one once: evaluation
    resets every environment with its episode's seed, which restores all of its state, so a
    reused environment gives the same episode as a fresh one (tested). Making them is a
    large part of an evaluation where environments are slow to build (FrankaKitchen: about
    0.3 s each)."""

    def __init__(self) -> None:
        self._envs: dict[str, list[gym.Env[Any, Any]]] = {}

    def take(self, spec: EvalEnv, n: int) -> list[gym.Env[Any, Any]]:
        """``n`` environments of ``spec``, made on first use."""
        made = self._envs.setdefault(json.dumps(spec.to_dict(), sort_keys=True, default=str), [])
        made.extend(spec.make() for _ in range(n - len(made)))
        return made[:n]

    def close(self) -> None:
        for made in self._envs.values():
            for env in made:
                env.close()
        self._envs.clear()


def _episode_success(metric: SuccessMetric, info: dict[str, Any], so_far: float) -> float:
    if metric == "success":
        return max(so_far, float(bool(info.get("success", False))))
    if metric == "tasks":
        return float(len(info.get("episode_task_completions", ())))
    return so_far


def reset_options(env_id: str, episode: int, episodes: int) -> dict[str, Any] | None:
    if env_id == projectile.PROJECTILE_ENV_ID:
        return {"height": float(projectile.test_heights(episodes)[episode])}
    return None


def one_blas_thread() -> threadpool_limits:
    """A context in which NumPy's BLAS runs on one thread. Rollouts call their policy on a
    few rows per step, where extra BLAS threads only wait on each other; with every core
    busy (a sweep beside a recording) that wait made a zoo snapshot's 16-row forward pass
    take 24 ms instead of 0.19 ms on the 2-core CPU."""
    return threadpool_limits(limits=1, user_api="blas")


def evaluate(
    policy: Callable[[np.ndarray], np.ndarray],
    env: str | EvalEnv,
    seeds: list[int],
    episodes: int,
    max_steps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    pool: EnvPool | None = None,
) -> Episodes:
    """``episodes`` episodes per training seed: returns and success, shape
    (len(seeds), episodes).

    ``policy`` maps observations of shape (len(seeds), episodes, obs_dim) to environment
    actions of shape (len(seeds), episodes, act_dim). With a ``pool`` the environments are
    taken from it and left open for the next evaluation; without one they are made here
    and closed.
    """
    with one_blas_thread():
        return _evaluate(policy, env, seeds, episodes, max_steps, env_kwargs, pool)


def _evaluate(
    policy: Callable[[np.ndarray], np.ndarray],
    env: str | EvalEnv,
    seeds: list[int],
    episodes: int,
    max_steps: int | None,
    env_kwargs: dict[str, Any] | None,
    pool: EnvPool | None,
) -> Episodes:
    spec = EvalEnv(env) if isinstance(env, str) else env
    if env_kwargs:
        spec = replace(spec, kwargs={**spec.kwargs, **env_kwargs})
    n_seeds = len(seeds)
    own = pool is None
    pool = EnvPool() if pool is None else pool
    made = pool.take(spec, n_seeds * episodes)
    envs = [made[i * episodes : (i + 1) * episodes] for i in range(n_seeds)]
    obs_list = []
    for i, seed in enumerate(seeds):
        for k in range(episodes):
            obs, _ = envs[i][k].reset(
                seed=reset_seed(Stream.EVAL_RESET, seed, k),
                options=reset_options(spec.id, k, episodes),
            )
            obs_list.append(spec.observe(obs))
    obs_dim = obs_list[0].shape[0]
    obs_batch = np.stack(obs_list).reshape(n_seeds, episodes, obs_dim)
    returns = np.zeros((n_seeds, episodes))
    success = np.zeros((n_seeds, episodes))
    alive = np.ones((n_seeds, episodes), bool)
    lengths = np.zeros((n_seeds, episodes), np.int64)
    limit = max_steps or 100_000
    for _ in range(limit):
        if not alive.any():
            break
        actions = np.asarray(policy(obs_batch))
        for i in range(n_seeds):
            for k in range(episodes):
                if not alive[i, k]:
                    continue
                obs, reward, terminated, truncated, info = envs[i][k].step(actions[i, k])
                returns[i, k] += float(reward)
                lengths[i, k] += 1
                success[i, k] = _episode_success(spec.success, info, success[i, k])
                obs_batch[i, k] = spec.observe(obs)
                if terminated or truncated:
                    alive[i, k] = False
    if own:
        pool.close()
    return Episodes(returns, None if spec.success == "none" else success, lengths)
