"""Meta-weight studies (paper, Appendices F and G): what the meta-scoring network learned.

For every transition of a run's dataset: the learned weight, the critic's min-Q and the
advantage ``Q - V``; per episode: the mean weight and the return. Pearson correlations
summarise them (Appendix F reports 0.24 for weight vs Q and Appendix G 0.954 for
per-trajectory mean weight vs return, both on hopper-medium-expert).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from vaco.algos.vaco import VACO, first_order_advantage
from vaco.data import device_arrays
from vaco.data.checks import row_tiers
from vaco.errors import VacoError
from vaco.io import atomic_write
from vaco.loop.diagnostics import weight_shares
from vaco.loop.run import load_run
from vaco.provenance import stamp_figure


def pearson(x: np.ndarray, y: np.ndarray) -> float:
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if len(x) < 2 or x.std() == 0 or y.std() == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Rank correlation, ties given their mean rank (scipy's, which JAX already requires)."""
    from scipy.stats import spearmanr

    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if len(x) < 2 or x.std() == 0 or y.std() == 0:
        return float("nan")
    return float(spearmanr(x, y).statistic)


def batch_rows(n: int, batch_size: int) -> list[np.ndarray]:
    """The row indices of `sample_weights`'s batches: consecutive slices of a fixed random
    permutation of ``n`` rows, the last one filled by wrapping around."""
    order = np.random.default_rng(0).permutation(n)
    size = min(batch_size, n)
    padded = np.concatenate([order, order[: (-n) % size]])
    return [padded[i : i + size] for i in range(0, len(padded), size)]


def sample_weights(algo: VACO, state: Any, data: Any, batch_size: int) -> dict[str, np.ndarray]:
    """Weights, min-Q, the advantage ``Q - V``, the first-order advantage
    ``(a - pi(s)) . grad_a Q(s, pi(s))`` and the policy's value ``Q(s, pi(s))`` for every
    transition, in batches of ``batch_size``. The first-order advantage is what the one-step
    hypergradient rewards a sample for (vaco-design.md).

    Weights are normalised within each batch as in training; batches are consecutive slices
    of a fixed random permutation so every batch is a representative sample.
    """
    n = int(data.rewards.shape[0])
    weights, qs, vs, firsts, q_pis = (np.zeros(n) for _ in range(5))

    @jax.jit
    def score(idx: jax.Array) -> tuple[jax.Array, ...]:
        batch = type(data)(*(x[idx] for x in data))
        q_params = state.critic.q.params
        q = algo.value.min_q(q_params, batch.observations, batch.actions)
        v = algo.value.value.apply(state.critic.v.params, batch.observations)
        pi = algo.act(state, batch.observations)
        q_fn = lambda o, a: algo.value.min_q(q_params, o, a)  # noqa: E731
        first = first_order_advantage(q_fn, batch.observations, batch.actions, pi)
        return algo.weights_for(state, batch), q, v, first, q_fn(batch.observations, pi)

    for idx in batch_rows(n, batch_size):
        w, q, v, first, q_pi = (np.asarray(a) for a in score(jnp.asarray(idx)))
        weights[idx], qs[idx], vs[idx], firsts[idx], q_pis[idx] = w, q, v, first, q_pi
    return {
        "weight": weights,
        "q": qs,
        "advantage": qs - vs,
        "first_order_advantage": firsts,
        "policy_value": q_pis,
    }


def load_vaco_seed(out: str | os.PathLike[str], seed: int | None = None) -> tuple[Any, Any, int]:
    """(run, state, seed) of one seed of a stored VACO run (its first unless ``seed``)."""
    stored = load_run(Path(out))
    run = stored.run
    if not isinstance(run.algo, VACO):
        raise VacoError(
            f"{out}: a {run.run.algo} run has no meta network; weights exist only for vaco*"
        )
    state, seed = seed_state(stored, seed)
    return run, state, seed


def seed_state(stored: Any, seed: int | None = None) -> tuple[Any, int]:
    """(state, seed) of one seed of a stored run (`vaco.loop.run.load_run`; its first unless
    ``seed``): the seeds' stacked state indexed at that seed."""
    seeds = stored.run.seeds
    seed = seeds[0] if seed is None else seed
    if seed not in seeds:
        raise VacoError(f"seed {seed} is not in this run (seeds {seeds})")
    i = seeds.index(seed)
    return jax.tree_util.tree_map(lambda x: x[i], stored.carry.state), seed


def study_run(out: str | os.PathLike[str], seed: int | None = None) -> dict[str, Any]:
    """Correlations of the learned weights of a VACO run (first seed unless ``seed``)."""
    run, state, seed = load_vaco_seed(out, seed)
    dataset = run.dataset
    data = device_arrays(run.prep.apply(dataset))
    per = sample_weights(run.algo, state, data, run.config.batch_size)
    ep = dataset.episode_ids
    ep_weight = np.bincount(ep, weights=per["weight"]) / dataset.episode_lengths
    returns = dataset.episode_returns
    tiers = row_tiers(dataset)
    shares = {} if tiers is None else weight_shares(per["weight"], tiers)
    return {
        "run": str(out),
        "seed": seed,
        "transitions": dataset.n_transitions,
        "episodes": dataset.n_episodes,
        "pearson_weight_q": pearson(per["weight"], per["q"]),
        "pearson_weight_advantage": pearson(per["weight"], per["advantage"]),
        "pearson_weight_first_order_advantage": pearson(
            per["weight"], per["first_order_advantage"]
        ),
        "pearson_episode_weight_return": pearson(ep_weight, returns),
        "weight_share_by_tier": shares,
        "row_share_by_tier": {t: float(np.mean(tiers == t)) for t in shares}
        if tiers is not None
        else {},
        "weight_mean": float(per["weight"].mean()),
        "weight_std": float(per["weight"].std()),
        "per_sample": per,
        "episode_weight": ep_weight,
        "episode_return": returns,
    }


def plot_study(study: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Appendix F/G-style scatter plots: weight vs Q, and per-episode mean weight vs return."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    per = study["per_sample"]
    axes[0].scatter(per["q"], per["weight"], s=2, alpha=0.4)
    axes[0].set_xlabel("Q(s, a)")
    axes[0].set_ylabel("meta weight")
    axes[0].set_title(f"per sample, Pearson {study['pearson_weight_q']:.3f}", fontsize=9)
    axes[1].scatter(study["episode_return"], study["episode_weight"], s=4, alpha=0.5)
    axes[1].set_xlabel("episode return")
    axes[1].set_ylabel("mean meta weight")
    axes[1].set_title(
        f"per episode, Pearson {study['pearson_episode_weight_return']:.3f}", fontsize=9
    )
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    stamp_figure(fig, seed=study["seed"], transitions=study["transitions"])
    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    finally:
        plt.close(fig)
