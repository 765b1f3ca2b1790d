"""`vaco data score`: which demonstrations does a trained VACO run rate highly?

The meta network's weight of every transition (normalised within training-size batches, as
in training), averaged per episode, ranks the episodes; beside it, the same ranking by the
run's own IQL critic (the mean advantage ``Q - V`` per episode), so a user sees whether the
meta network adds anything over the critic alone. Where the episodes carry a known quality
(vaco's recorded tiers), both rankings are scored: the area under the ROC curve of telling
each pair of tiers apart, and the Pearson correlation with the episode return.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import jax.numpy as jnp
import numpy as np

from vaco.algos.configs import IQLConfig
from vaco.algos.iql import awr_weights
from vaco.analysis.weights import load_vaco_seed, pearson, sample_weights
from vaco.data import device_arrays, load_dataset
from vaco.data.checks import row_tiers
from vaco.errors import VacoError
from vaco.io import atomic_write, write_text
from vaco.loop.diagnostics import weight_shares

TIER_ORDER = ("random", "medium-replay", "medium", "expert")
"""Known tiers from worst to best (others sort by their mean return)."""
WEIGHT_QUANTILES = (0.0, 0.1, 0.5, 0.9, 1.0)
"""Quantiles of the transition weights that `score_run` reports."""
STEP_BINS = (0, 50, 100, 200, 400, 700, 1000)
"""Edges of the steps-into-the-episode bins of `weight_by_step` (the last bin is open)."""


def auroc(scores: np.ndarray, positive: np.ndarray) -> float:
    """P(score of a random positive > score of a random negative), ties counting half."""
    from scipy.stats import rankdata

    pos, neg = scores[positive], scores[~positive]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    ranks = rankdata(np.concatenate([pos, neg]))  # ties get their average rank
    return float((ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def tier_shares(weight: np.ndarray, row_tier: np.ndarray) -> dict[str, dict[str, float]]:
    """Each tier's share of the total weight beside its share of the rows (equal shares:
    no preference)."""
    rows = weight_shares(np.ones(len(row_tier)), row_tier)
    return {t: {"weight": w, "rows": rows[t]} for t, w in weight_shares(weight, row_tier).items()}


def weight_by_step(
    weight: np.ndarray, step: np.ndarray, row_tier: np.ndarray | None
) -> list[dict[str, Any]]:
    """Mean weight of the rows ``STEP_BINS[k] <= step < STEP_BINS[k + 1]`` steps into their
    episode, per tier: it shows whether weights rank the tiers or the phase of an episode
    (where one tier's episodes end early, its rows sit in the early bins)."""
    tiers = np.full(len(weight), "all") if row_tier is None else row_tier
    rows = []
    edges = (*STEP_BINS, np.inf)
    for lo, hi in zip(edges, edges[1:], strict=False):
        in_bin = (step >= lo) & (step < hi)
        entry: dict[str, Any] = {"from": int(lo), "to": None if hi == np.inf else int(hi)}
        for t in sorted(set(tiers.tolist())):
            mask = in_bin & (tiers == t)
            entry[t] = {
                "rows": int(mask.sum()),
                "mean_weight": float(weight[mask].mean()) if mask.any() else None,
            }
        rows.append(entry)
    return rows


def within_episode_pearson(x: np.ndarray, y: np.ndarray, episode: np.ndarray) -> float:
    """Pearson of ``x`` and ``y`` with each episode's mean taken from both: whether ``x``
    orders the rows inside their episodes (the actions along one trajectory) as ``y`` does,
    apart from which episodes it favours."""
    rows = np.bincount(episode)
    x = np.asarray(x, np.float64)
    y = np.asarray(y, np.float64)
    x_mean = np.bincount(episode, weights=x) / rows
    y_mean = np.bincount(episode, weights=y) / rows
    return pearson(x - x_mean[episode], y - y_mean[episode])


def effective_share(weight: np.ndarray) -> float:
    """The effective sample size over the rows, ``(sum w)^2 / (n sum w^2)``: 1 when every
    row weighs the same, ``k / n`` when ``k`` rows share all the weight."""
    w = np.asarray(weight, np.float64)
    return float(w.sum() ** 2 / (len(w) * np.sum(w**2)))


def top_share(weight: np.ndarray, fraction: float = 0.1) -> float:
    """The share of the total weight that the heaviest ``fraction`` of rows holds (at least
    one row): ``fraction`` when every row weighs the same, near 1 for a filter."""
    w = np.sort(np.asarray(weight, np.float64))[::-1]
    return float(w[: max(1, int(len(w) * fraction))].sum() / w.sum())


def iql_weights(advantage: np.ndarray) -> np.ndarray:
    """IQL's policy weights ``min(exp(beta A), max_weight)`` at its default beta and clip."""
    cfg = IQLConfig()
    return np.asarray(awr_weights(jnp.asarray(advantage), cfg.beta, cfg.max_weight))


def score_run(
    run_dir: str | Path, dataset: str | None = None, seed: int | None = None
) -> dict[str, Any]:
    """Per-transition and per-episode weights of ``dataset`` (default: the run's own) under
    the meta network of a VACO run (its first seed unless ``seed``)."""
    run, state, seed = load_vaco_seed(run_dir, seed)
    data = run.dataset if dataset is None else load_dataset(dataset)
    if (data.obs_dim, data.act_dim) != (run.dataset.obs_dim, run.dataset.act_dim):
        raise VacoError(
            f"{dataset}: obs/act sizes {data.obs_dim}/{data.act_dim}, but the run was trained on "
            f"{run.dataset.obs_dim}/{run.dataset.act_dim}; score data of the same environment"
        )
    per = sample_weights(
        run.algo, state, device_arrays(run.prep.apply(data)), run.config.batch_size
    )
    ep = data.episode_ids
    lengths = data.episode_lengths
    episode_weight = np.bincount(ep, weights=per["weight"]) / lengths
    episode_advantage = np.bincount(ep, weights=per["advantage"]) / lengths
    tiers = row_tiers(data)
    episode_tier = None if tiers is None else tiers[data.episode_starts]
    returns = data.episode_returns
    iql = iql_weights(per["advantage"])
    result: dict[str, Any] = {
        "run": str(run_dir),
        "seed": seed,
        "dataset": data.info.name,
        "transition_weight": per["weight"],
        "transition_advantage": per["advantage"],
        "episode_id": ep,
        "episode_start": data.episode_starts,
        "episode_length": lengths,
        "episode_return": returns,
        "episode_weight": episode_weight,
        "episode_advantage": episode_advantage,
        "episode_tier": episode_tier,
        "pearson_return": {
            "meta_weight": pearson(episode_weight, returns),
            "iql_advantage": pearson(episode_advantage, returns),
        },
        # inside episodes: does the meta weight order the actions as the advantage does?
        "pearson_advantage_within_episode": within_episode_pearson(
            per["weight"], per["advantage"], ep
        ),
        # how concentrated: the meta weights against IQL's exp(beta A) at its defaults
        "effective_share": {
            "meta_weight": effective_share(per["weight"]),
            "iql_weight": effective_share(iql),
        },
        "top_tenth_share": {
            "meta_weight": top_share(per["weight"]),
            "iql_weight": top_share(iql),
        },
        # a threshold of the signal shows as weights piled at two values (vaco-design.md)
        "weight_quantiles": {
            f"{q:g}": float(np.quantile(per["weight"], q)) for q in WEIGHT_QUANTILES
        },
        "auroc": {},
        "by_step": weight_by_step(
            per["weight"], np.arange(len(ep)) - data.episode_starts[ep], tiers
        ),
    }
    if tiers is not None:
        result["tier_shares"] = tier_shares(per["weight"], tiers)
    if episode_tier is not None:
        names = sorted(
            set(episode_tier.tolist()),
            key=lambda t: (TIER_ORDER.index(t) if t in TIER_ORDER else len(TIER_ORDER), t),
        )
        for lo, hi in zip(names, names[1:], strict=False):
            mask = np.isin(episode_tier, [lo, hi])
            positive = episode_tier[mask] == hi
            result["auroc"][f"{hi} vs {lo}"] = {
                "meta_weight": auroc(episode_weight[mask], positive),
                "iql_advantage": auroc(episode_advantage[mask], positive),
            }
    return result


def write_scores(result: dict[str, Any], out: str | Path) -> tuple[Path, Path]:
    """``weights.npz`` (per transition and per episode) and ``episodes.csv`` (ranked by the
    meta weight, best first) in ``out``."""
    out = Path(out)
    arrays = {
        k: np.asarray(v)
        for k, v in result.items()
        if isinstance(v, np.ndarray) and v.dtype != object
    }
    npz = atomic_write(out / "weights.npz", lambda tmp: np.savez(tmp, **arrays))  # type: ignore[arg-type]
    order = np.argsort(-result["episode_weight"], kind="stable")
    adv_rank = np.empty(len(order), int)
    adv_rank[np.argsort(-result["episode_advantage"], kind="stable")] = np.arange(1, len(order) + 1)
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(
        [
            "rank",
            "episode",
            "start",
            "length",
            "return",
            "mean_weight",
            "tier",
            "iql_advantage",
            "iql_rank",
        ]
    )
    tiers = result["episode_tier"]
    for rank, e in enumerate(order, 1):
        writer.writerow(
            [
                rank,
                int(e),
                int(result["episode_start"][e]),
                int(result["episode_length"][e]),
                f"{result['episode_return'][e]:.4f}",
                f"{result['episode_weight'][e]:.6f}",
                "" if tiers is None else tiers[e],
                f"{result['episode_advantage'][e]:.6f}",
                int(adv_rank[e]),
            ]
        )
    return npz, write_text(out / "episodes.csv", buffer.getvalue())
