"""IQL (Kostrikov et al., 2022) with a deterministic policy, as in CORL: value learning from
`vaco.algos.value` and advantage-weighted regression for the policy,

``J_pi = mean_i min(exp(beta * (Q'(s_i, a_i) - V(s_i))), max_weight) * ||pi(s_i) - a_i||^2``.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp

from vaco.algos.base import CommonConfig, Metrics, Phase, State, doc
from vaco.algos.bc import PolicyPart
from vaco.algos.value import IQLValue
from vaco.data.sampling import Batch


def awr_weights(advantage: jax.Array, beta: float, max_weight: float) -> jax.Array:
    """``min(exp(beta * advantage), max_weight)``, with no gradient."""
    return jax.lax.stop_gradient(jnp.minimum(jnp.exp(beta * advantage), max_weight))


@dataclass(frozen=True)
class ValueConfig(CommonConfig):
    """Fields of IQL's value learning."""

    expectile: float = doc("expectile tau of the V regression (0.9 is IQL's AntMaze choice)", 0.7)


@dataclass(frozen=True)
class IQLConfig(ValueConfig):
    """IQL: expectile V, TD Q on V(s'), AWR policy extraction."""

    beta: float = doc("inverse temperature of the advantage weights", 3.0)
    max_weight: float = doc("clip of the advantage weights", 100.0)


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


class ValueAndPolicy:
    """The parts of every algorithm built on IQL's critic: `IQLValue` and a BC-style policy.

    Owns ``critic``, ``critic_target``, ``value`` and ``policy`` in the state.
    """

    def __init__(self, config: ValueConfig, obs_dim: int, act_dim: int) -> None:
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.value = make_value(config)
        self.policy = PolicyPart(config, act_dim)

    def init(self, key: jax.Array) -> State:
        kv, kp = jax.random.split(key)
        return {
            **self.value.init(kv, self.obs_dim, self.act_dim),
            **self.policy.init(kp, self.obs_dim),
        }

    def act(self, state: State, obs: jax.Array) -> jax.Array:
        return self.policy.net.apply(state["policy"].params, obs)

    def q_values(self, state: State, obs: jax.Array, act: jax.Array) -> jax.Array:
        """min(Q1, Q2) of the online critic (for diagnostics)."""
        return self.value.min_q(state["critic"].params, obs, act)


class IQL(ValueAndPolicy):
    name = "iql"

    def __init__(self, config: IQLConfig, obs_dim: int, act_dim: int) -> None:
        super().__init__(config, obs_dim, act_dim)
        self.config = config

    def update(self, state: State, batch: Batch, key: jax.Array) -> tuple[State, Metrics]:
        del key
        state, value_metrics, advantage = self.value.update_with_advantage(state, batch)
        weights = awr_weights(advantage, self.config.beta, self.config.max_weight)
        state, policy_metrics = self.policy.weighted_step(state, batch, weights)
        return state, {**value_metrics, **policy_metrics, "weight_mean": jnp.mean(weights)}

    def phases(self, steps: int) -> list[Phase]:
        return [Phase("joint", steps, self.update)]
