"""Batched evaluation: many environments stepped together, one policy call per step for all
of them (and for every seed at once).

Environment seeds are deterministic and never shared: episode ``k`` of training seed ``s``
resets with ``vaco.seeding.reset_seed(Stream.EVAL_RESET, s, k)``. The projectile toy is
evaluated as the paper does, at evenly spaced heights.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import vaco.envs  # noqa: F401  (registers vaco's environments)
from vaco.envs import projectile
from vaco.errors import VacoError
from vaco.seeding import Stream, reset_seed


def make_env(env_id: str, **kwargs: Any) -> gym.Env[Any, Any]:
    try:
        return gym.make(env_id, **kwargs)
    except Exception as exc:  # gymnasium raises several types for unknown or broken ids
        raise VacoError(
            f"could not make environment '{env_id}' ({type(exc).__name__}: {exc}); "
            "pass an installed Gymnasium id with --env"
        ) from exc


def env_sizes(env_id: str) -> tuple[int, int, np.ndarray, np.ndarray]:
    """(obs_dim, act_dim, action_low, action_high) of a Box/Box environment."""
    env = make_env(env_id)
    obs_space, act_space = env.observation_space, env.action_space
    env.close()
    if not isinstance(obs_space, gym.spaces.Box) or not isinstance(act_space, gym.spaces.Box):
        raise VacoError(f"{env_id}: vaco needs Box observation and action spaces")
    return (
        int(np.prod(obs_space.shape)),
        int(np.prod(act_space.shape)),
        np.asarray(act_space.low, np.float32).reshape(-1),
        np.asarray(act_space.high, np.float32).reshape(-1),
    )


def reset_options(env_id: str, episode: int, episodes: int) -> dict[str, Any] | None:
    if env_id == projectile.PROJECTILE_ENV_ID:
        return {"height": float(projectile.test_heights(episodes)[episode])}
    return None


def evaluate(
    policy: Callable[[np.ndarray], np.ndarray],
    env_id: str,
    seeds: list[int],
    episodes: int,
    max_steps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> np.ndarray:
    """Returns of ``episodes`` episodes per training seed, shape (len(seeds), episodes).

    ``policy`` maps observations of shape (len(seeds), episodes, obs_dim) to environment
    actions of shape (len(seeds), episodes, act_dim).
    """
    n_seeds = len(seeds)
    envs = [[make_env(env_id, **(env_kwargs or {})) for _ in range(episodes)] for _ in seeds]
    obs_list = []
    for i, seed in enumerate(seeds):
        for k in range(episodes):
            obs, _ = envs[i][k].reset(
                seed=reset_seed(Stream.EVAL_RESET, seed, k),
                options=reset_options(env_id, k, episodes),
            )
            obs_list.append(np.asarray(obs, np.float32).reshape(-1))
    obs_dim = obs_list[0].shape[0]
    obs_batch = np.stack(obs_list).reshape(n_seeds, episodes, obs_dim)
    returns = np.zeros((n_seeds, episodes))
    alive = np.ones((n_seeds, episodes), bool)
    limit = max_steps or 100_000
    for _ in range(limit):
        if not alive.any():
            break
        actions = np.asarray(policy(obs_batch))
        for i in range(n_seeds):
            for k in range(episodes):
                if not alive[i, k]:
                    continue
                obs, reward, terminated, truncated, _ = envs[i][k].step(actions[i, k])
                returns[i, k] += float(reward)
                obs_batch[i, k] = np.asarray(obs, np.float32).reshape(-1)
                if terminated or truncated:
                    alive[i, k] = False
    for row in envs:
        for env in row:
            env.close()
    return returns
