"""TD3 (Fujimoto et al., 2018) run offline, and TD3+BC (Fujimoto & Gu, 2021).

Critic: twin Q on ``r + gamma * (1 - terminal) * min Q'(s', clip(pi'(s') + eps))`` with
``eps = clip(N(0, policy_noise), -noise_clip, noise_clip)``. Actor, every ``policy_delay``
steps: TD3 minimises ``-mean Q1(s, pi(s))``; TD3+BC minimises
``-lambda * mean Q1(s, pi(s)) + mean (pi(s) - a)^2`` with ``lambda = alpha / mean|Q1|``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from vaco.algos.base import (
    Metrics,
    Net,
    Phase,
    apply_grads,
    copy_params,
    init_net,
    make_optimizer,
    polyak,
)
from vaco.algos.configs import TD3BCConfig, TD3Config
from vaco.algos.value import td_target, twin_q_loss
from vaco.data.sampling import Batch
from vaco.nets import Policy, TwinQ, hidden_sizes


def td3bc_actor_loss(q: jax.Array, pred: jax.Array, actions: jax.Array, alpha: float) -> jax.Array:
    """TD3+BC's actor loss; ``alpha = inf`` is not allowed, use `td3_actor_loss` instead."""
    lam = jax.lax.stop_gradient(alpha / (jnp.mean(jnp.abs(q)) + 1e-8))
    return -lam * jnp.mean(q) + jnp.mean((pred - actions) ** 2)


def td3_actor_loss(q: jax.Array) -> jax.Array:
    return -jnp.mean(q)


class TD3State(NamedTuple):
    policy: Net
    policy_target: Any
    critic: Net
    critic_target: Any
    step: jax.Array
    """Updates so far (the actor steps every ``policy_delay``-th)."""


class TD3:
    name = "td3"

    def __init__(self, config: TD3Config, obs_dim: int, act_dim: int) -> None:
        self.config, self.obs_dim, self.act_dim = config, obs_dim, act_dim
        sizes = hidden_sizes(config.hidden, config.n_layers)
        self.actor, self.critic = Policy(sizes, act_dim), TwinQ(sizes)
        self.opt = make_optimizer(config.lr, config.adam_eps, config.weight_decay)

    def init(self, key: jax.Array) -> TD3State:
        ka, kc = jax.random.split(key)
        obs, act = jnp.zeros((1, self.obs_dim)), jnp.zeros((1, self.act_dim))
        actor_params = self.actor.init(ka, obs)
        critic_params = self.critic.init(kc, obs, act)
        return TD3State(
            policy=init_net(self.opt, actor_params),
            policy_target=copy_params(actor_params),
            critic=init_net(self.opt, critic_params),
            critic_target=copy_params(critic_params),
            step=jnp.zeros((), jnp.int32),
        )

    def actor_loss(self, q: jax.Array, pred: jax.Array, batch: Batch) -> jax.Array:
        del pred, batch
        return td3_actor_loss(q)

    def critic_target(self, state: TD3State, batch: Batch, key: jax.Array | None) -> jax.Array:
        """``r + gamma * (1 - terminal) * min Q'(s', clip(pi'(s') + eps))``, no gradient;
        ``key`` None: no smoothing noise."""
        cfg = self.config
        next_a = self.actor.apply(state.policy_target, batch.next_observations)
        if key is not None:
            noise = jax.random.normal(key, batch.actions.shape) * cfg.policy_noise
            next_a = next_a + jnp.clip(noise, -cfg.noise_clip, cfg.noise_clip)
        next_a = jnp.clip(next_a, -1, 1)
        tq1, tq2 = self.critic.apply(state.critic_target, batch.next_observations, next_a)
        return jax.lax.stop_gradient(td_target(batch, jnp.minimum(tq1, tq2), cfg.discount))

    def representation_loss(self, state: TD3State, batch: Batch) -> jax.Array:
        """What trains a pixel encoder in front of TD3 (DrQ+BC, `vaco.algos.pixels`): the
        critic's TD loss, its target without smoothing noise."""
        q1, q2 = self.critic.apply(state.critic.params, batch.observations, batch.actions)
        return twin_q_loss(q1, q2, self.critic_target(state, batch, None))

    def update(self, state: TD3State, batch: Batch, key: jax.Array) -> tuple[TD3State, Metrics]:
        cfg = self.config
        target = self.critic_target(state, batch, key)

        def critic_loss(params: object) -> jax.Array:
            q1, q2 = self.critic.apply(params, batch.observations, batch.actions)
            return twin_q_loss(q1, q2, target)

        cl, cg = jax.value_and_grad(critic_loss)(state.critic.params)
        critic = apply_grads(self.opt, state.critic, cg)

        def actor_loss(params: object) -> tuple[jax.Array, jax.Array]:
            pred = self.actor.apply(params, batch.observations)
            q, _ = self.critic.apply(critic.params, batch.observations, pred)
            return self.actor_loss(q, pred, batch), q

        (al, q), ag = jax.value_and_grad(actor_loss, has_aux=True)(state.policy.params)
        stepped = apply_grads(self.opt, state.policy, ag)
        do_actor = (state.step % cfg.policy_delay) == 0

        def pick(new: Any, old: Any) -> Any:
            return jax.tree_util.tree_map(lambda n, o: jnp.where(do_actor, n, o), new, old)

        policy = pick(stepped, state.policy)
        new = TD3State(
            policy=policy,
            policy_target=pick(
                polyak(state.policy_target, policy.params, cfg.tau), state.policy_target
            ),
            critic=critic,
            critic_target=pick(
                polyak(state.critic_target, critic.params, cfg.tau), state.critic_target
            ),
            step=state.step + 1,
        )
        return new, {"critic_loss": cl, "actor_loss": al, "q_policy": jnp.mean(q)}

    def phases(self, steps: int) -> list[Phase[TD3State]]:
        return [Phase("train", steps, self.update)]

    def act(self, state: TD3State, obs: jax.Array) -> jax.Array:
        return self.actor.apply(state.policy.params, obs)

    def q_values(self, state: TD3State, obs: jax.Array, act: jax.Array) -> jax.Array:
        """min(Q1, Q2) of the online critic (for diagnostics)."""
        q1, q2 = self.critic.apply(state.critic.params, obs, act)
        return jnp.minimum(q1, q2)


class TD3BC(TD3):
    name = "td3bc"
    config: TD3BCConfig

    def actor_loss(self, q: jax.Array, pred: jax.Array, batch: Batch) -> jax.Array:
        return td3bc_actor_loss(q, pred, batch.actions, self.config.alpha)
