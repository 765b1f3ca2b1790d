"""Record D4RL-layout datasets by rolling policies out in Gymnasium environments.

Rollouts are batched: ``n_envs`` environments step together and the policy is called once per
step for all of them. Episode ``k`` of a recording with seed ``s`` resets with
``vaco.seeding.reset_seed(Stream.RECORD_RESET, s, k)``, so the same call gives the same bytes.

A recording ends when ``size`` transitions are collected; each environment's unfinished
episode is cut there and its last row flagged as a timeout (a truncation, not a terminal).
Episodes are stored contiguously, environment by environment.

This module records the ``random`` tier (a uniform policy) and any vaco-exported policy
(``policy_seedN.npz``) as a named tier, with reference scores from 100-episode averages. D4RL's
SAC tiers (medium, medium-replay, expert, medium-expert) are in `vaco.recording.zoo`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

import vaco.envs  # noqa: F401  (registers vaco's environments)
from vaco.data.dataset import TRANSITION_KEYS, Dataset, DatasetInfo, episode_starts_from_flags
from vaco.data.scores import D4RL_REFERENCE_SCORES, env_family
from vaco.envs.make import env_sizes, make_env
from vaco.errors import VacoError
from vaco.evaluate import evaluate, one_blas_thread
from vaco.export import NumpyPolicy
from vaco.provenance import recorded_with
from vaco.seeding import Stream, generator, reset_seed

Policy = Callable[[np.ndarray], np.ndarray]


def uniform_policy(low: np.ndarray, high: np.ndarray, rng: np.random.Generator) -> Policy:
    def act(obs: np.ndarray) -> np.ndarray:
        return rng.uniform(low, high, size=(len(obs), *low.shape)).astype(np.float32)

    return act


def collect(
    policy: Policy, env_id: str, size: int, seed: int, n_envs: int = 8
) -> dict[str, np.ndarray]:
    """``size`` transitions of ``policy`` in ``env_id``, as D4RL-layout arrays."""
    if size <= 0:
        raise VacoError(f"dataset size must be positive, got {size}")
    with one_blas_thread():
        return _collect(policy, env_id, size, seed, n_envs)


def _collect(
    policy: Policy, env_id: str, size: int, seed: int, n_envs: int
) -> dict[str, np.ndarray]:
    n_envs = max(1, min(n_envs, size))
    envs = [make_env(env_id) for _ in range(n_envs)]
    per_env: list[dict[str, list[Any]]] = [{k: [] for k in TRANSITION_KEYS} for _ in envs]
    episode = 0
    obs = []
    for env in envs:
        o, _ = env.reset(seed=reset_seed(Stream.RECORD_RESET, seed, episode))
        episode += 1
        obs.append(np.asarray(o, np.float32).reshape(-1))
    collected = 0
    while collected < size:
        actions = np.asarray(policy(np.stack(obs)))
        for i, env in enumerate(envs):
            if collected >= size:
                break
            o2, r, term, trunc, _ = env.step(actions[i])
            o2 = np.asarray(o2, np.float32).reshape(-1)
            buf = per_env[i]
            buf["observations"].append(obs[i])
            buf["actions"].append(np.asarray(actions[i], np.float32).reshape(-1))
            buf["rewards"].append(float(r))
            buf["next_observations"].append(o2)
            buf["terminals"].append(bool(term))
            buf["timeouts"].append(bool(trunc) and not term)
            collected += 1
            if term or trunc:
                o2, _ = env.reset(seed=reset_seed(Stream.RECORD_RESET, seed, episode))
                episode += 1
                o2 = np.asarray(o2, np.float32).reshape(-1)
            obs[i] = o2
    for env in envs:
        env.close()
    parts: dict[str, list[np.ndarray]] = {k: [] for k in TRANSITION_KEYS}
    for buf in per_env:
        if not buf["observations"]:
            continue
        if not (buf["terminals"][-1] or buf["timeouts"][-1]):
            buf["timeouts"][-1] = True  # the data budget cut this episode
        for k in TRANSITION_KEYS:
            parts[k].append(np.asarray(buf[k], np.float32))
    return {k: np.concatenate(v).astype(np.float32) for k, v in parts.items()}


def average_return(policy: Policy, env_id: str, episodes: int, seed: int) -> float:
    """Mean undiscounted return over ``episodes`` full episodes (D4RL used 100)."""
    return float(
        evaluate(
            lambda o: policy(o.reshape(-1, o.shape[-1])).reshape(*o.shape[:-1], -1),
            env_id,
            [seed],
            episodes,
        ).returns.mean()
    )


def recorded_info(
    env_id: str, tier: str, ref_min: float | None, ref_max: float | None, extra: dict[str, Any]
) -> DatasetInfo:
    """The metadata every recorded tier carries."""
    return DatasetInfo(
        name=f"{env_id}-{tier}",
        env_id=env_id,
        ref_min_score=ref_min,
        ref_max_score=ref_max,
        tier=tier,
        source="vaco",
        extra={**extra, "recorded_with": recorded_with()},
    )


def make_dataset(arrays: dict[str, np.ndarray], info: DatasetInfo) -> Dataset:
    """A recorded dataset; its metadata also counts the transitions and episodes."""
    starts = episode_starts_from_flags(arrays["terminals"], arrays["timeouts"])
    counts = {"transitions": len(arrays["rewards"]), "episodes": len(starts)}
    return Dataset(
        **arrays, episode_starts=starts, info=replace(info, extra={**info.extra, **counts})
    )


def record_tier(
    env_id: str,
    tier: str,
    size: int,
    seed: int,
    policy_path: str | None = None,
    reference_episodes: int = 100,
    n_envs: int = 8,
) -> Dataset:
    """One tier: ``random`` (uniform actions) or any name with a vaco-exported policy file.

    The dataset's ``ref_min_score`` is the random policy's average return over
    ``reference_episodes`` episodes, as D4RL computed it; ``ref_max_score`` comes from D4RL's
    table when the environment belongs to a D4RL family (an expert of our own is not trained
    yet).
    """
    obs_dim, act_dim, low, high = env_sizes(env_id)
    if tier == "random":
        policy = uniform_policy(low, high, generator(Stream.ACTION_NOISE, seed))
        how = "uniform random actions"
    elif policy_path is not None:
        policy = NumpyPolicy.load(policy_path)
        if policy.obs_mean.shape[0] != obs_dim or policy.low.shape[0] != act_dim:
            raise VacoError(
                f"{policy_path}: the policy's observation/action sizes do not match {env_id}; "
                "record with a policy trained for this environment"
            )
        how = f"vaco-exported policy {policy_path}"
    else:
        raise VacoError(
            f"tier '{tier}' needs a behaviour policy: pass --policy FILE.npz (only 'random' needs none)"
        )
    arrays = collect(policy, env_id, size, seed, n_envs)
    ref_min = (
        average_return(
            uniform_policy(low, high, generator(Stream.REFERENCE, seed)),
            env_id,
            reference_episodes,
            seed,
        )
        if reference_episodes
        else None
    )
    family = env_family(env_id)
    ref_max = D4RL_REFERENCE_SCORES[family][1] if family else None
    info = recorded_info(
        env_id,
        tier,
        ref_min,
        ref_max,
        {
            "how": how,
            "seed": seed,
            "size": size,
            "reference_episodes": reference_episodes,
            "ref_max_source": "d4rl table" if family else None,
            "env_spec_version": gym.spec(env_id).version,
        },
    )
    return make_dataset(arrays, info)
