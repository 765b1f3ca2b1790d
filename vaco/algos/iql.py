"""IQL (Kostrikov et al., 2022) with a deterministic policy, as in CORL: value learning from
`vaco.algos.value` and advantage-weighted regression for the policy,

``J_pi = mean_i min(exp(beta * (Q'(s_i, a_i) - V(s_i))), max_weight) * ||pi(s_i) - a_i||^2``.
"""

from __future__ import annotations

from functools import partial
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from vaco.algos.base import Metrics, Net, Phase
from vaco.algos.bc import PolicyPart
from vaco.algos.configs import IQLConfig, ValueConfig
from vaco.algos.value import IQLValue, ValueState
from vaco.data.sampling import Batch


def awr_weights(advantage: jax.Array, beta: float, max_weight: float) -> jax.Array:
    """``min(exp(beta * advantage), max_weight)``, with no gradient."""
    return jax.lax.stop_gradient(jnp.minimum(jnp.exp(beta * advantage), max_weight))


def make_value(cfg: ValueConfig) -> IQLValue:
    return IQLValue(
        cfg.hidden,
        cfg.n_layers,
        cfg.lr,
        cfg.adam_eps,
        cfg.weight_decay,
        cfg.discount,
        cfg.tau,
        cfg.expectile,
    )


class IQLState(NamedTuple):
    critic: ValueState
    policy: Net


class ValueAndPolicy:
    """The parts of every algorithm built on IQL's critic: `IQLValue` and a BC-style policy.

    Its states have a ``critic`` (`ValueState`) and a ``policy`` (`Net`).
    """

    def __init__(
        self, config: ValueConfig, obs_dim: int, act_dim: int, policy_dropout: float = 0.0
    ) -> None:
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.value = make_value(config)
        self.policy = PolicyPart(config, act_dim, dropout=policy_dropout)

    def init_iql_state(self, key: jax.Array) -> IQLState:
        kv, kp = jax.random.split(key)
        return IQLState(
            self.value.init(kv, self.obs_dim, self.act_dim), self.policy.init(kp, self.obs_dim)
        )

    def value_update(self, state: Any, batch: Batch, key: jax.Array) -> tuple[Any, Metrics]:
        """One IQL value step on ``state.critic``, the policy left alone (a value phase)."""
        del key
        critic, metrics = self.value.update(state.critic, batch)
        return state._replace(critic=critic), metrics

    def representation_loss(self, state: Any, batch: Batch) -> jax.Array:
        """What trains a pixel encoder in front of IQL's critic (`vaco.algos.pixels`)."""
        return self.value.loss(state.critic, batch)

    def act(self, state: Any, obs: jax.Array) -> jax.Array:
        return self.policy.net.apply(state.policy.params, obs)

    def q_values(self, state: Any, obs: jax.Array, act: jax.Array) -> jax.Array:
        """min(Q1, Q2) of the online critic (for diagnostics)."""
        return self.value.min_q(state.critic.q.params, obs, act)


class IQL(ValueAndPolicy):
    name = "iql"

    def __init__(self, config: IQLConfig, obs_dim: int, act_dim: int) -> None:
        super().__init__(config, obs_dim, act_dim, config.policy_dropout)
        self.config = config

    def init(self, key: jax.Array) -> IQLState:
        return self.init_iql_state(key)

    def update(
        self, state: IQLState, batch: Batch, key: jax.Array, total: int | None = None
    ) -> tuple[IQLState, Metrics]:
        critic, value_metrics, advantage = self.value.update_with_advantage(state.critic, batch)
        weights = awr_weights(advantage, self.config.beta, self.config.max_weight)
        policy, policy_metrics = self.policy.weighted_step(state.policy, batch, weights, key, total)
        metrics = {**value_metrics, **policy_metrics, "weight_mean": jnp.mean(weights)}
        return IQLState(critic, policy), metrics

    def phases(self, steps: int) -> list[Phase[IQLState]]:
        return [Phase("train", steps, partial(self.update, total=steps))]
