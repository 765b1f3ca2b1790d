"""IQL's in-sample value learning (Kostrikov et al., 2022), shared by IQL, VACO and the
heuristic-weighted BC variants.

- ``V`` by expectile regression on the target critic's min-Q:
  ``L_V = E[|tau - 1(u < 0)| u^2]``, ``u = min(Q1', Q2')(s, a) - V(s)``.
- ``Q`` regressed on ``r + gamma * (1 - terminal) * V(s')`` (both twins).
- Polyak-averaged targets.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax

from vaco.algos.base import (
    Metrics,
    Net,
    apply_grads,
    copy_params,
    init_net,
    make_optimizer,
    polyak,
)
from vaco.data.sampling import Batch
from vaco.nets import TwinQ, ValueNet, hidden_sizes


def expectile_loss(diff: jax.Array, expectile: float) -> jax.Array:
    """``mean(|tau - 1(diff < 0)| * diff^2)``."""
    weight = jnp.where(diff > 0, expectile, 1.0 - expectile)
    return jnp.mean(weight * diff**2)


def td_target(batch: Batch, next_v: jax.Array, discount: float) -> jax.Array:
    return batch.rewards + discount * (1.0 - batch.terminals) * next_v


def twin_q_loss(q1: jax.Array, q2: jax.Array, target: jax.Array) -> jax.Array:
    return jnp.mean((q1 - target) ** 2) + jnp.mean((q2 - target) ** 2)


class ValueState(NamedTuple):
    """IQL's value networks: the twin critic, its Polyak target and V."""

    q: Net
    q_target: Any
    v: Net


class IQLValue:
    """The value half of IQL, on a `ValueState`."""

    def __init__(
        self,
        hidden: int,
        n_layers: int,
        lr: float,
        eps: float,
        weight_decay: float,
        discount: float,
        tau: float,
        expectile: float,
    ) -> None:
        sizes = hidden_sizes(hidden, n_layers)
        self.critic = TwinQ(sizes)
        self.value = ValueNet(sizes)
        self.opt = make_optimizer(lr, eps, weight_decay)
        self.discount, self.tau, self.expectile = discount, tau, expectile

    def init(self, key: jax.Array, obs_dim: int, act_dim: int) -> ValueState:
        kq, kv = jax.random.split(key)
        obs, act = jnp.zeros((1, obs_dim)), jnp.zeros((1, act_dim))
        critic_params = self.critic.init(kq, obs, act)
        value_params = self.value.init(kv, obs)
        return ValueState(
            q=init_net(self.opt, critic_params),
            q_target=copy_params(critic_params),
            v=init_net(self.opt, value_params),
        )

    def min_q(self, critic_params: object, obs: jax.Array, act: jax.Array) -> jax.Array:
        q1, q2 = self.critic.apply(critic_params, obs, act)
        return jnp.minimum(q1, q2)

    def loss(self, state: ValueState, batch: Batch) -> jax.Array:
        """``L_V + L_Q`` at the current parameters, targets without gradient: what a pixel
        encoder in front of the critic is trained on."""
        target_q = jax.lax.stop_gradient(
            self.min_q(state.q_target, batch.observations, batch.actions)
        )
        v = self.value.apply(state.v.params, batch.observations)
        next_v = self.value.apply(state.v.params, batch.next_observations)
        target = jax.lax.stop_gradient(td_target(batch, next_v, self.discount))
        q1, q2 = self.critic.apply(state.q.params, batch.observations, batch.actions)
        return expectile_loss(target_q - v, self.expectile) + twin_q_loss(q1, q2, target)

    def update(self, state: ValueState, batch: Batch) -> tuple[ValueState, Metrics]:
        state, metrics, _ = self.update_with_advantage(state, batch)
        return state, metrics

    def update_with_advantage(
        self, state: ValueState, batch: Batch
    ) -> tuple[ValueState, Metrics, jax.Array]:
        """One value step; also returns ``min Q'(s, a) - V(s)`` from before the step (no
        gradient), the advantage IQL's policy extraction uses (as in CORL), so it costs no
        second pass through the target critic."""
        target_q = self.min_q(state.q_target, batch.observations, batch.actions)

        def v_loss(params: object) -> tuple[jax.Array, jax.Array]:
            v = self.value.apply(params, batch.observations)
            return expectile_loss(target_q - v, self.expectile), v

        (vl, v), vg = jax.value_and_grad(v_loss, has_aux=True)(state.v.params)
        value = apply_grads(self.opt, state.v, vg)

        next_v = self.value.apply(value.params, batch.next_observations)
        target = jax.lax.stop_gradient(td_target(batch, next_v, self.discount))

        def q_loss(params: object) -> tuple[jax.Array, jax.Array]:
            q1, q2 = self.critic.apply(params, batch.observations, batch.actions)
            return twin_q_loss(q1, q2, target), q1

        (ql, q1), qg = jax.value_and_grad(q_loss, has_aux=True)(state.q.params)
        critic = apply_grads(self.opt, state.q, qg)
        new = ValueState(
            q=critic, q_target=polyak(state.q_target, critic.params, self.tau), v=value
        )
        metrics = {
            "value_loss": vl,
            "critic_loss": ql,
            "v_mean": jnp.mean(v),
            "q_mean": jnp.mean(q1),
            "value_grad_norm": optax.global_norm(vg),
        }
        return new, metrics, jax.lax.stop_gradient(target_q - v)


__all__ = ["IQLValue", "ValueState", "expectile_loss", "td_target", "twin_q_loss"]
