"""Checks a dataset should pass before a result on it is trusted, and the Monte-Carlo returns
that the critic's calibration is measured against.

- `sanity_report`: ``next_observations`` continue into the next row within every episode,
  rows are distinct (a generator that overwrites a buffer it stored makes them repeat), and
  actions are predictable from observations (a linear least-squares fit explains part of
  their variance; recorded policies are functions of the state, so R^2 near 0 means the
  rows are shuffled or misaligned).
- `discounted_returns`: ``G_t = r_t + gamma * G_{t+1}`` within each episode.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vaco.data.dataset import Dataset


def sanity_report(dataset: Dataset, max_rows: int = 200_000) -> dict[str, Any]:
    """Continuity, distinctness and action predictability; ``ok`` is True when all pass."""
    obs, nxt = dataset.observations, dataset.next_observations
    starts = np.zeros(len(obs), bool)
    starts[dataset.episode_starts] = True
    inner = ~starts[1:]  # row i+1 continues row i's episode
    gap = np.abs(nxt[:-1][inner] - obs[1:][inner]).max(axis=-1) if inner.any() else np.zeros(0)
    continuity = float(np.mean(gap <= 1e-5)) if len(gap) else 1.0
    n = min(len(obs), max_rows)
    distinct = len(np.unique(obs[:n], axis=0)) / n
    x = np.concatenate([obs[:n], np.ones((n, 1), obs.dtype)], axis=1).astype(np.float64)
    y = dataset.actions[:n].astype(np.float64)
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = ((y - x @ coef) ** 2).sum(axis=0)
    total = ((y - y.mean(axis=0)) ** 2).sum(axis=0) + 1e-12
    r2 = float(np.mean(1.0 - residual / total))
    report = {
        "transitions": len(obs),
        "episodes": len(dataset.episode_starts),
        "next_obs_continuity": continuity,
        "distinct_obs_fraction": float(distinct),
        "action_r2_linear": r2,
    }
    report["ok"] = continuity >= 0.999 and distinct >= 0.99 and r2 >= 0.05
    return report


def discounted_returns(
    rewards: np.ndarray,
    episode_starts: np.ndarray,
    discount: float,
    terminals: np.ndarray,
) -> np.ndarray:
    """Discounted return-to-go of every row, within its episode.

    An episode that ends without a terminal (a timeout, or the end of the file) is cut, not
    ended: its last row bootstraps with the episode's mean reward as if it went on forever,
    ``r_mean / (1 - gamma)``, the stationary guess that keeps late rows comparable to early
    ones. Nothing is added after a terminal row, at an episode's end or inside it (AntMaze's
    goal rows are terminal while the trajectory goes on).
    """
    n = len(rewards)
    out = np.zeros(n, np.float64)
    bounds = [*episode_starts.tolist(), n]
    for begin, end in zip(bounds[:-1], bounds[1:], strict=True):
        r = rewards[begin:end].astype(np.float64)
        tail = 0.0 if terminals[end - 1] else float(r.mean()) / (1.0 - discount)
        g = tail
        for t in range(end - begin - 1, -1, -1):
            g = r[t] + (0.0 if terminals[begin + t] else discount * g)
            out[begin + t] = g
    return out


def row_tiers(dataset: Dataset) -> np.ndarray | None:
    """The behaviour tier of every row, from a mixture's ``part_tiers`` and
    ``part_transitions`` metadata (vaco's medium-expert recordings) or its repeating
    ``tier_cycle`` (the projectile mixture), or the dataset's own tier
    for every row; None when neither is known."""
    extra = dataset.info.extra or {}
    if "tier_cycle" in extra:  # rows of several behaviours interleaved (the projectile mixture)
        return np.resize(np.asarray(extra["tier_cycle"]), dataset.n_transitions)
    if "part_tiers" in extra and "part_transitions" in extra:
        sizes = [int(n) for n in extra["part_transitions"]]
        if sum(sizes) == dataset.n_transitions:
            return np.repeat(np.asarray(extra["part_tiers"]), sizes)
    if dataset.info.tier and dataset.info.tier != "medium-expert":
        return np.full(dataset.n_transitions, dataset.info.tier)
    return None
