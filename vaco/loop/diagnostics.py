"""What a run reports about its own health, beside the losses: the critic's calibration and
a warning when meta weights collapse.

- `Calibration`: Q on a fixed sample of the data against the sample's Monte-Carlo discounted
  return (`vaco.data.checks.discounted_returns`, on the rewards the critic learns, so after
  the reward preprocessing), computed once when the run loads. Logged as
  ``train/q_calibration_bias`` (mean Q minus mean return, in the learned reward's units),
  ``train/q_calibration_ratio`` (mean Q over mean return) and ``train/q_calibration_corr``
  (Pearson over the sample). Any algorithm with a ``q_values(state, obs, act)`` method gets it.
- `TierShares`: on a dataset whose rows carry their behaviour tier (vaco's medium-expert
  recordings), the share of the total meta weight that each tier's rows get, on a fixed
  sample drawn in equal parts from each tier, weighed in training-size batches. Logged as
  ``train/weight_share_TIER``; with equal parts, 0.5 each means no preference.
- `ESSWatch`: the meta weights' effective sample size ``(sum w)^2 / (B sum w^2)`` as a
  fraction of the batch; when its chunk mean stays below ``threshold`` for ``patience``
  chunks in a row, the run warns once (progress bar, stderr and a ``warning`` row in
  metrics.jsonl) and names the options to look at.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from vaco.data.checks import discounted_returns, row_tiers
from vaco.data.dataset import Dataset
from vaco.data.sampling import Batch

CALIBRATION_ROWS = 2048
ESS_THRESHOLD = 0.1
ESS_PATIENCE = 2


class Calibration:
    def __init__(self, algo: Any, processed: Dataset, discount: float) -> None:
        returns = discounted_returns(
            processed.rewards, processed.episode_starts, discount, processed.terminals
        )
        n = processed.n_transitions
        idx = np.sort(np.random.default_rng(0).permutation(n)[: min(CALIBRATION_ROWS, n)])
        self.obs = jnp.asarray(processed.observations[idx])
        self.act = jnp.asarray(processed.actions[idx])
        self.returns = returns[idx]
        self._q = jax.jit(jax.vmap(algo.q_values, in_axes=(0, None, None)))

    def metrics(self, state: Any) -> list[dict[str, float]]:
        """Per seed: bias, ratio and correlation of Q against the Monte-Carlo return."""
        q = np.asarray(self._q(state, self.obs, self.act), np.float64)
        g = self.returns
        rows = []
        for qs in q:
            corr = float(np.corrcoef(qs, g)[0, 1]) if qs.std() > 0 and g.std() > 0 else 0.0
            rows.append(
                {
                    "train/q_calibration_bias": float(qs.mean() - g.mean()),
                    "train/q_calibration_ratio": float(qs.mean() / g.mean())
                    if abs(g.mean()) > 1e-8
                    else float("nan"),
                    "train/q_calibration_corr": corr,
                }
            )
        return rows


def weight_shares(weights: np.ndarray, tiers: np.ndarray) -> dict[str, float]:
    """Each tier's share of the total weight of ``weights`` (rows labelled by ``tiers``)."""
    total = float(np.sum(weights))
    return {str(t): float(weights[tiers == t].sum() / total) for t in sorted(set(tiers.tolist()))}


class TierShares:
    def __init__(self, algo: Any, data: Batch, raw: Dataset, batch_size: int) -> None:
        """``data``: the run's preprocessed transitions on the device; ``raw``: the dataset
        they came from, whose metadata names the tiers."""
        tiers = row_tiers(raw)
        self.names = [] if tiers is None else sorted(set(tiers.tolist()))
        if tiers is None or len(self.names) < 2:
            return
        rng = np.random.default_rng(0)
        total = max(1, CALIBRATION_ROWS // batch_size) * batch_size
        per = total // len(self.names)
        idx = np.concatenate([rng.choice(np.flatnonzero(tiers == t), per) for t in self.names])
        idx = np.concatenate([idx, rng.choice(len(tiers), total - len(idx))])
        idx = idx[rng.permutation(total)]
        self.labels = tiers[idx]
        self.batches = Batch(*(x[idx].reshape((-1, batch_size) + x.shape[1:]) for x in data))

        def weights(state: Any) -> jax.Array:
            return jax.vmap(lambda b: algo.weights_for(state, b))(self.batches).reshape(-1)

        self._weights = jax.jit(jax.vmap(weights))

    def metrics(self, state: Any) -> list[dict[str, float]] | None:
        """Per seed: each tier's share of the sample's total weight."""
        if len(self.names) < 2:
            return None
        w = np.asarray(self._weights(state), np.float64)
        return [
            {f"train/weight_share_{t}": v for t, v in weight_shares(ws, self.labels).items()}
            for ws in w
        ]


class ESSWatch:
    def __init__(self, n_seeds: int) -> None:
        self.low = np.zeros(n_seeds, int)
        self.warned = np.zeros(n_seeds, bool)

    def update(self, ess: np.ndarray) -> list[tuple[int, str]]:
        """``ess`` per seed for one chunk; returns (seed index, message) for new warnings."""
        out = []
        for i, value in enumerate(ess):
            self.low[i] = self.low[i] + 1 if value < ESS_THRESHOLD else 0
            if self.low[i] >= ESS_PATIENCE and not self.warned[i]:
                self.warned[i] = True
                out.append(
                    (
                        i,
                        f"meta weights collapsed: effective sample size {value:.3f} of the batch "
                        f"(below {ESS_THRESHOLD} for {self.low[i]} chunks); look at meta_output, "
                        "weight_ratio, meta_lr and meta_adam_eps",
                    )
                )
        return out
