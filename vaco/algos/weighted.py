"""Heuristic-weighted BC on the same IQL critic (paper, Section 5.4 and Figure 3).

Value phase: IQL value learning. Policy phase: the critic is frozen and the policy minimises
Eq. 5 with fixed heuristic weights instead of a learned meta network:

- ``value``: weights from the critic scaled by the reciprocal of its mean magnitude, as in
  TD3+BC's ``lambda = 1 / mean|Q|``: ``w_i = clip(Q_i / mean_j |Q_j|, 0, max_weight)``, so
  larger values get larger weights. The paper does not spell the formula out; this is our
  reading of "the reciprocal of value as weight (13)".
- ``awr``: IQL's advantage weights ``min(exp(beta * (Q - V)), max_weight)``.
- ``state-advantage``: ``exp(state_scale z(V) + advantage_scale z(Q - V))``, z() standardising
  over the batch, the exponent clipped to the batch median +- log(weight_ratio) / 2 and the
  weights scaled to mean 1, as VACO's are. It ranks states by their value as well as the
  actions at a state: the family that benchmarks/weight_families.py scores against issue 19's
  point 3, applied as it is, so a member's score is known apart from how well VACO's meta
  network learns it.

With ``weight_ratio`` r the weights are also floored at ``max_weight / r``, so no two differ
by more than r, the bound VACO's meta network works under (``VACOConfig.weight_ratio``): the
same heuristic at VACO's bound tells the bound's cost from the learned weights'.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp

from vaco.algos.base import Metrics, Phase, standardize
from vaco.algos.configs import WeightedBCConfig
from vaco.algos.iql import IQLState, ValueAndPolicy, awr_weights
from vaco.data.sampling import Batch
from vaco.errors import VacoError


def value_weights(q: jax.Array, max_weight: float) -> jax.Array:
    scale = 1.0 / (jnp.mean(jnp.abs(q)) + 1e-8)
    return jax.lax.stop_gradient(jnp.clip(q * scale, 0.0, max_weight))


def state_advantage_weights(
    v: jax.Array, advantage: jax.Array, state_scale: float, advantage_scale: float, ratio: float
) -> jax.Array:
    """Mean-1 weights ``exp(state_scale z(v) + advantage_scale z(advantage))`` over the batch,
    any two within a factor ``ratio`` (0: unbounded), with no gradient."""
    z_v, z_adv = standardize(v, eps=1e-8), standardize(advantage, eps=1e-8)
    logit = state_scale * z_v + advantage_scale * z_adv
    if ratio:
        mid, half = jnp.median(logit), jnp.log(ratio) / 2
        logit = jnp.clip(logit, mid - half, mid + half)
    weights = jnp.exp(logit - jnp.max(logit))
    return jax.lax.stop_gradient(weights / jnp.mean(weights))


def floor_to_ratio(weights: jax.Array, max_weight: float, ratio: float) -> jax.Array:
    """``max(weights, max_weight / ratio)``: weights clipped at ``max_weight`` then differ by
    at most ``ratio``."""
    return jnp.maximum(weights, max_weight / ratio)


class WeightedBC(ValueAndPolicy):
    frozen_representation_phases = ("policy",)
    """The policy phase keeps the critic, and so a pixel encoder, fixed."""

    name = "weighted-bc"

    def __init__(self, config: WeightedBCConfig, obs_dim: int, act_dim: int) -> None:
        if config.weight_ratio and config.weight_ratio <= 1.0:
            raise VacoError(f"weight_ratio must be 0 or above 1 (got {config.weight_ratio})")
        if config.weight_ratio and config.weighting == "value":
            raise VacoError(
                "weight_ratio bounds awr and state-advantage weights; use it with one of them"
            )
        super().__init__(config, obs_dim, act_dim)
        self.config = config

    def init(self, key: jax.Array) -> IQLState:
        return self.init_iql_state(key)

    def weights(self, state: IQLState, batch: Batch) -> jax.Array:
        cfg = self.config
        q = self.value.min_q(state.critic.q.params, batch.observations, batch.actions)
        if cfg.weighting == "value":
            return value_weights(q, cfg.max_weight)
        v = self.value.value.apply(state.critic.v.params, batch.observations)
        if cfg.weighting == "state-advantage":
            return state_advantage_weights(
                v, q - v, cfg.state_scale, cfg.advantage_scale, cfg.weight_ratio
            )
        weights = awr_weights(q - v, cfg.beta, cfg.max_weight)
        if cfg.weight_ratio:
            weights = floor_to_ratio(weights, cfg.max_weight, cfg.weight_ratio)
        return weights

    def policy_update(
        self, state: IQLState, batch: Batch, key: jax.Array, total: int | None = None
    ) -> tuple[IQLState, Metrics]:
        del key
        weights = self.weights(state, batch)
        policy, metrics = self.policy.weighted_step(state.policy, batch, weights, total=total)
        spread = {"weight_mean": jnp.mean(weights), "weight_std": jnp.std(weights)}
        return state._replace(policy=policy), {**metrics, **spread}

    def phases(self, steps: int) -> list[Phase[IQLState]]:
        k1 = self.config.value_steps or steps
        return [
            Phase("value", k1, self.value_update, evaluates=False),
            Phase("policy", steps, partial(self.policy_update, total=steps)),
        ]
