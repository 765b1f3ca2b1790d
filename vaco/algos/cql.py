"""CQL (Kumar et al., 2020): SAC with a conservative critic, CQL(H) with importance sampling.

Critic: the twin-Q TD loss on ``r + gamma * (1 - terminal) * min Q'(s', a')`` with
``a' ~ pi(s')`` (the deterministic backup: no entropy term) plus, for each twin,

``alpha_cql * mean_s [ temp * logsumexp_j((Q(s, a_j) - log mu(a_j)) / temp) - Q(s, a_data) ]``

over ``a_j``: ``n_actions`` uniform actions (``log mu = -act_dim log 2``) and ``n_actions``
policy samples at ``s`` and at ``s'`` (their own log-probabilities), which pushes Q down off
the data and up on it. Actor and temperature: SAC's, ``alpha log pi(a|s) - min Q(s, a)`` and
``-log_alpha (log pi + target_entropy)``. Evaluation acts with ``tanh(mean)``.

Defaults are the CQL paper's for Gym locomotion: ``alpha_cql = 5``, 10 sampled actions,
temperature 1, policy learning rate 1e-4 against the critic's 3e-4, no Lagrange threshold,
three hidden layers of 256 units, raw rewards.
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
from vaco.algos.configs import CQLConfig
from vaco.algos.value import td_target, twin_q_loss
from vaco.data.sampling import Batch
from vaco.nets import LOG_STD_MAX, LOG_STD_MIN, GaussianPolicy, TwinQ, hidden_sizes, sample_action


def conservative_penalty(q_sampled: jax.Array, q_data: jax.Array, temperature: float) -> jax.Array:
    """``mean(temp * logsumexp(q_sampled / temp, axis=0) - q_data)``: ``q_sampled`` is
    (samples, batch), already minus each sample's log-density."""
    soft_max = temperature * jax.scipy.special.logsumexp(q_sampled / temperature, axis=0)
    return jnp.mean(soft_max - q_data)


class CQLState(NamedTuple):
    policy: Net
    """The tanh-Gaussian actor."""
    critic: Net
    critic_target: Any
    log_alpha: Net
    """log of SAC's entropy temperature."""


class CQL:
    name = "cql"
    log_std_bounds = (LOG_STD_MIN, LOG_STD_MAX)
    """Marks the exported policy as a Gaussian actor (its deterministic action is tanh(mean))."""

    def __init__(self, config: CQLConfig, obs_dim: int, act_dim: int) -> None:
        self.config, self.obs_dim, self.act_dim = config, obs_dim, act_dim
        sizes = hidden_sizes(config.hidden, config.n_layers)
        self.actor, self.critic = GaussianPolicy(sizes, act_dim), TwinQ(sizes)
        self.critic_opt = make_optimizer(config.lr, config.adam_eps, config.weight_decay)
        self.actor_opt = make_optimizer(config.policy_lr, config.adam_eps, config.weight_decay)
        self.target_entropy = -float(act_dim)

    def init(self, key: jax.Array) -> CQLState:
        ka, kc = jax.random.split(key)
        obs, act = jnp.zeros((1, self.obs_dim)), jnp.zeros((1, self.act_dim))
        critic = self.critic.init(kc, obs, act)
        log_alpha = jnp.asarray(jnp.log(self.config.init_alpha), jnp.float32)
        return CQLState(
            policy=init_net(self.actor_opt, self.actor.init(ka, obs)),
            critic=init_net(self.critic_opt, critic),
            critic_target=copy_params(critic),
            log_alpha=init_net(self.actor_opt, log_alpha),
        )

    def sample(self, params: Any, obs: jax.Array, key: jax.Array) -> tuple[jax.Array, jax.Array]:
        mean, log_std = self.actor.apply(params, obs)
        return sample_action(mean, log_std, key)

    def sampled_q(
        self, critic_params: Any, policy_params: Any, batch: Batch, key: jax.Array
    ) -> tuple[jax.Array, jax.Array]:
        """Each twin's Q at the penalty's sampled actions minus their log-densities, shape
        (3 n_actions, B): uniform actions, then policy actions at s, then at s'."""
        n, b, d = self.config.n_actions, batch.rewards.shape[0], self.act_dim
        k_rand, k_cur, k_next = jax.random.split(key, 3)
        obs = jnp.broadcast_to(batch.observations, (n, *batch.observations.shape))
        nxt = jnp.broadcast_to(batch.next_observations, obs.shape)
        rand = jax.random.uniform(k_rand, (n, b, d), minval=-1.0, maxval=1.0)
        rand_logp = jnp.full((n, b), -d * jnp.log(2.0))
        cur, cur_logp = self.sample(policy_params, obs, k_cur)
        nxt_a, nxt_logp = self.sample(policy_params, nxt, k_next)
        actions = jnp.concatenate([rand, cur, nxt_a])
        logp = jax.lax.stop_gradient(jnp.concatenate([rand_logp, cur_logp, nxt_logp]))
        actions = jax.lax.stop_gradient(actions)
        states = jnp.concatenate([obs, obs, obs])
        q1, q2 = self.critic.apply(critic_params, states, actions)
        return q1 - logp, q2 - logp

    def update(self, state: CQLState, batch: Batch, key: jax.Array) -> tuple[CQLState, Metrics]:
        cfg = self.config
        k_next, k_penalty, k_actor = jax.random.split(key, 3)
        next_a, _ = self.sample(state.policy.params, batch.next_observations, k_next)
        tq1, tq2 = self.critic.apply(state.critic_target, batch.next_observations, next_a)
        target = jax.lax.stop_gradient(td_target(batch, jnp.minimum(tq1, tq2), cfg.discount))

        def critic_loss(params: Any) -> tuple[jax.Array, tuple[jax.Array, jax.Array]]:
            q1, q2 = self.critic.apply(params, batch.observations, batch.actions)
            s1, s2 = self.sampled_q(params, state.policy.params, batch, k_penalty)
            penalty = conservative_penalty(s1, q1, cfg.temperature) + conservative_penalty(
                s2, q2, cfg.temperature
            )
            td = twin_q_loss(q1, q2, target)
            return td + cfg.alpha_cql * penalty, (td, penalty)

        (cl, (td, penalty)), cg = jax.value_and_grad(critic_loss, has_aux=True)(state.critic.params)
        critic = apply_grads(self.critic_opt, state.critic, cg)
        alpha = jnp.exp(state.log_alpha.params)

        def actor_loss(params: Any) -> tuple[jax.Array, jax.Array]:
            a, logp = self.sample(params, batch.observations, k_actor)
            q1, q2 = self.critic.apply(critic.params, batch.observations, a)
            return jnp.mean(alpha * logp - jnp.minimum(q1, q2)), logp

        (al, logp), ag = jax.value_and_grad(actor_loss, has_aux=True)(state.policy.params)
        policy = apply_grads(self.actor_opt, state.policy, ag)
        entropy_gap = jax.lax.stop_gradient(jnp.mean(logp) + self.target_entropy)
        log_alpha = apply_grads(self.actor_opt, state.log_alpha, -entropy_gap)
        new = CQLState(
            policy=policy,
            critic=critic,
            critic_target=polyak(state.critic_target, critic.params, cfg.tau),
            log_alpha=log_alpha,
        )
        metrics = {
            "critic_loss": cl,
            "td_loss": td,
            "cql_penalty": penalty,
            "actor_loss": al,
            "alpha": alpha,
            "target_mean": jnp.mean(target),
        }
        return new, metrics

    def phases(self, steps: int) -> list[Phase[CQLState]]:
        return [Phase("train", steps, self.update)]

    def act(self, state: CQLState, obs: jax.Array) -> jax.Array:
        mean, _ = self.actor.apply(state.policy.params, obs)
        return jnp.tanh(mean)

    def q_values(self, state: CQLState, obs: jax.Array, act: jax.Array) -> jax.Array:
        """min(Q1, Q2) of the online critic (for diagnostics)."""
        q1, q2 = self.critic.apply(state.critic.params, obs, act)
        return jnp.minimum(q1, q2)
