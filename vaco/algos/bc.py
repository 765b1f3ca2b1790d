"""Behaviour cloning (paper, Eq. 4) and the weighted BC loss of Eq. 5, shared by every
BC-style policy extraction in vaco.

- ``J_BC(phi) = mean_i ||pi_phi(s_i) - a_i||^2``
- ``J_BC^w(phi) = mean_i w_i ||pi_phi(s_i) - a_i||^2``
"""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import optax

from vaco.algos.base import (
    Metrics,
    Net,
    Phase,
    apply_grads,
    init_net,
    make_optimizer,
)
from vaco.algos.configs import BCConfig, PolicyConfig
from vaco.data.sampling import Batch
from vaco.errors import VacoError
from vaco.nets import Policy, hidden_sizes


def per_sample_bc_losses(pred: jax.Array, actions: jax.Array) -> jax.Array:
    """``l_i = ||pi(s_i) - a_i||^2`` for each sample, shape (B,)."""
    return jnp.sum((pred - actions) ** 2, axis=-1)


def bc_loss(pred: jax.Array, actions: jax.Array) -> jax.Array:
    """Eq. 4."""
    return jnp.mean(per_sample_bc_losses(pred, actions))


def weighted_bc_loss(pred: jax.Array, actions: jax.Array, weights: jax.Array) -> jax.Array:
    """Eq. 5."""
    return jnp.mean(weights * per_sample_bc_losses(pred, actions))


def cosine_factor(done: jax.Array, total: int) -> jax.Array:
    """The learning rate's share after ``done`` of ``total`` steps on a cosine to 0
    (``optax.cosine_decay_schedule``'s curve): 1 at the start, 0 from ``total`` on."""
    progress = jnp.minimum(done / max(total, 1), 1.0)
    return 0.5 * (1.0 + jnp.cos(jnp.pi * progress))


class PolicyPart:
    """A deterministic tanh policy with its optimiser, on the policy's `Net`; ``dropout``
    applies to its training steps only. With ``policy_lr_schedule="cosine"`` each step's
    update is scaled by `cosine_factor` of the policy's Adam steps so far over ``total``, the
    length of the phase that trains it (its callers' `phases` pass it)."""

    def __init__(
        self, cfg: PolicyConfig, act_dim: int, lr: float | None = None, dropout: float = 0.0
    ) -> None:
        if not 0.0 <= dropout < 1.0:
            raise VacoError(f"policy_dropout must be in [0, 1) (got {dropout})")
        self.dropout, self.schedule = dropout, cfg.policy_lr_schedule
        self.net = Policy(hidden_sizes(cfg.hidden, cfg.n_layers), act_dim, dropout)
        self.opt = make_optimizer(cfg.lr if lr is None else lr, cfg.adam_eps, cfg.weight_decay)

    def init(self, key: jax.Array, obs_dim: int) -> Net:
        return init_net(self.opt, self.net.init(key, jnp.zeros((1, obs_dim))))

    def step_with_grads(self, policy: Net, grads: object, total: int | None = None) -> Net:
        """One Adam step from an already computed policy gradient, at the schedule's rate
        after the policy's steps so far (``total``: the phase's length; None: constant)."""
        if self.schedule == "constant" or total is None:
            return apply_grads(self.opt, policy, grads)
        done = optax.tree_utils.tree_get(policy.opt_state, "count")
        return apply_grads(self.opt, policy, grads, cosine_factor(done, total))

    def weighted_step(
        self,
        policy: Net,
        batch: Batch,
        weights: jax.Array,
        key: jax.Array | None = None,
        total: int | None = None,
    ) -> tuple[Net, Metrics]:
        """One Adam step on Eq. 5 with fixed weights (Eq. 7); ``key`` draws the dropout
        masks when the policy has dropout; ``total`` as in `step_with_grads`."""
        if self.dropout > 0.0 and key is None:
            raise VacoError("a policy with dropout needs a key for its training step")

        train = self.dropout > 0.0
        rngs = {"dropout": key} if train else {}

        def loss(params: object) -> jax.Array:
            pred = self.net.apply(params, batch.observations, deterministic=not train, rngs=rngs)
            return weighted_bc_loss(pred, batch.actions, weights)

        value, grads = jax.value_and_grad(loss)(policy.params)
        return self.step_with_grads(policy, grads, total), {"weighted_bc_loss": value}


class BCState(NamedTuple):
    policy: Net


class BC:
    name = "bc"

    def __init__(self, config: BCConfig, obs_dim: int, act_dim: int) -> None:
        self.config, self.obs_dim, self.act_dim = config, obs_dim, act_dim
        self.policy = PolicyPart(config, act_dim)

    def init(self, key: jax.Array) -> BCState:
        return BCState(self.policy.init(key, self.obs_dim))

    def update(
        self, state: BCState, batch: Batch, key: jax.Array, total: int | None = None
    ) -> tuple[BCState, Metrics]:
        del key
        ones = jnp.ones(batch.rewards.shape)
        policy, metrics = self.policy.weighted_step(state.policy, batch, ones, total=total)
        return BCState(policy), {"bc_loss": metrics["weighted_bc_loss"]}

    def representation_loss(self, state: BCState, batch: Batch) -> jax.Array:
        """What trains a pixel encoder in front of BC (`vaco.algos.pixels`): Eq. 4 itself."""
        return bc_loss(
            self.policy.net.apply(state.policy.params, batch.observations), batch.actions
        )

    def phases(self, steps: int) -> list[Phase[BCState]]:
        return [Phase("train", steps, partial(self.update, total=steps))]

    def act(self, state: BCState, obs: jax.Array) -> jax.Array:
        return self.policy.net.apply(state.policy.params, obs)
