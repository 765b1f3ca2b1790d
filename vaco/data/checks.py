"""Checks a dataset should pass before a result on it is trusted, and the Monte-Carlo returns
that the critic's calibration is measured against.

- `sanity_report`: ``next_observations`` continue into the next row within every episode,
  rows are distinct (a generator that overwrites a buffer it stored makes them repeat), and
  actions are predictable from observations (a linear least-squares fit explains part of
  their variance; recorded policies are functions of the state, so R^2 near 0 means the
  rows are shuffled or misaligned).
- Pixel datasets (`PixelDataset`) get the same three checks in pixel form: consecutive
  frames of an episode are closer to each other than frames drawn at random (a shuffled or
  misaligned file is not), rows' frames are distinct, and actions are predictable from
  average-pooled frame stacks (a linear fit, scored on rows it was not fitted on).
- `discounted_returns`: ``G_t = r_t + gamma * G_{t+1}`` within each episode.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vaco.data.dataset import Dataset
from vaco.data.pixels import PixelDataset

POOLED = 8
"""Pixel checks read frames average-pooled to POOLED x POOLED per channel."""


def sanity_report(dataset: Dataset | PixelDataset, max_rows: int = 200_000) -> dict[str, Any]:
    """Continuity, distinctness and action predictability; ``ok`` is True when all pass."""
    if isinstance(dataset, PixelDataset):
        return pixel_sanity_report(dataset)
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


def pixel_sanity_report(
    dataset: PixelDataset, max_rows: int = 20_000, block: int = 1000
) -> dict[str, Any]:
    """The checks of `sanity_report` for frames (see the module docstring), on at most
    ``max_rows`` rows spread over the dataset, ``block`` rows at a time so that the float
    copies stay small (20k rows of 84px stacks whole would take 10 GB as float64)."""
    rng = np.random.default_rng(0)
    n = dataset.n_transitions
    rows = np.sort(rng.choice(n, size=min(n, max_rows), replace=False))
    frames = dataset.frames
    others = rng.integers(0, len(frames), len(rows))
    adjacent = random_pair = 0.0
    seen: set[bytes] = set()
    pooled = []
    for start in range(0, len(rows), block):
        part = rows[start : start + block]
        index = dataset.frame_index[part]
        newest = frames[index]
        now = newest.astype(np.float32)
        adjacent += float(np.abs(frames[index + 1].astype(np.float32) - now).sum())
        random_pair += float(np.abs(frames[others[start : start + block]] - now).sum())
        seen.update(row.tobytes() for row in newest.reshape(len(part), -1))
        pooled.append(_pooled(dataset.observations(part)))
    coherence = 1.0 - adjacent / (random_pair + 1e-12)
    distinct = len(seen) / len(rows)
    y = dataset.actions[rows].astype(np.float64)
    r2 = _held_out_r2(np.concatenate(pooled), y, rng)
    report = {
        "transitions": n,
        "episodes": dataset.n_episodes,
        "frame_coherence": coherence,
        "distinct_obs_fraction": float(distinct),
        "action_r2_linear": r2,
    }
    report["ok"] = coherence >= 0.3 and distinct >= 0.99 and r2 >= 0.05
    return report


def _pooled(obs: np.ndarray) -> np.ndarray:
    """(N, C, H, W) uint8 -> (N, C * POOLED**2) float64 block means (edges cropped)."""
    n, c, h, w = obs.shape
    bh, bw = h // POOLED, w // POOLED
    crop = obs[:, :, : bh * POOLED, : bw * POOLED].astype(np.float64) / 255.0
    return crop.reshape(n, c, POOLED, bh, POOLED, bw).mean(axis=(3, 5)).reshape(n, -1)


def _held_out_r2(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> float:
    """R^2 of a ridge fit on a random half of the rows, scored on the other half."""
    order = rng.permutation(len(x))
    fit, test = order[: len(x) // 2], order[len(x) // 2 :]
    mean = x[fit].mean(axis=0)
    xf = np.concatenate([x[fit] - mean, np.ones((len(fit), 1))], axis=1)
    xt = np.concatenate([x[test] - mean, np.ones((len(test), 1))], axis=1)
    gram = xf.T @ xf + 1e-3 * len(fit) * np.eye(xf.shape[1])
    coef = np.linalg.solve(gram, xf.T @ y[fit])
    residual = ((y[test] - xt @ coef) ** 2).sum(axis=0)
    total = ((y[test] - y[test].mean(axis=0)) ** 2).sum(axis=0) + 1e-12
    return float(np.mean(1.0 - residual / total))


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
