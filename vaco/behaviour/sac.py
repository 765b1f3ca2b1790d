"""Soft actor-critic (Haarnoja et al., 2018) on vaco's networks, for training behaviour
policies online and keeping snapshots along the way, as D4RL's datasets were made.

`train_sac` steps one environment, stores every transition in a replay buffer that keeps
time order (so a prefix of it is D4RL's medium-replay), updates once per step after
``learning_starts``, and every ``snapshot_every`` steps evaluates the deterministic policy and
exports it (`vaco.export` format, so `NumpyPolicy` runs it).

Update (pure): critic on ``r + gamma (1 - d) (min Q'(s', a') - alpha log pi(a'|s'))``;
actor on ``alpha log pi(a|s) - min Q(s, a)``; temperature on
``-log_alpha (log pi + target_entropy)`` with ``target_entropy = -act_dim``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import flax.linen as nn
import jax
import jax.numpy as jnp
import numpy as np

from vaco.algos.base import Net, apply_grads, copy_params, init_net, make_optimizer, polyak
from vaco.evaluate import env_sizes, evaluate, make_env
from vaco.export import export_policy
from vaco.nets import MLP, TwinQ, hidden_sizes

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0


class GaussianPolicy(nn.Module):
    """tanh-squashed Gaussian; one MLP whose outputs are ``(mean, log_std)``. Its first
    ``act_dim`` outputs are the mean, so the deterministic policy is ``tanh(mean)``."""

    hidden: tuple[int, ...]
    act_dim: int

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        out = MLP(self.hidden, 2 * self.act_dim)(obs)
        mean, log_std = out[..., : self.act_dim], out[..., self.act_dim :]
        return mean, jnp.clip(log_std, LOG_STD_MIN, LOG_STD_MAX)


def sample_action(
    mean: jax.Array, log_std: jax.Array, key: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """A squashed sample and its log-probability (with the tanh correction)."""
    std = jnp.exp(log_std)
    u = mean + std * jax.random.normal(key, mean.shape)
    logp = jnp.sum(-0.5 * ((u - mean) / std) ** 2 - log_std - 0.5 * jnp.log(2 * jnp.pi), axis=-1)
    a = jnp.tanh(u)
    logp -= jnp.sum(jnp.log(1.0 - a**2 + 1e-6), axis=-1)
    return a, logp


@dataclass(frozen=True)
class SACConfig:
    hidden: int = 256
    n_layers: int = 3
    lr: float = 3e-4
    discount: float = 0.99
    tau: float = 0.005
    batch_size: int = 256
    learning_starts: int = 5000
    snapshot_every: int = 10_000
    eval_episodes: int = 10


class SACState(NamedTuple):
    actor: Net
    critic: Net
    critic_target: Any
    log_alpha: Net


class SAC:
    def __init__(self, config: SACConfig, obs_dim: int, act_dim: int) -> None:
        self.config, self.obs_dim, self.act_dim = config, obs_dim, act_dim
        sizes = hidden_sizes(config.hidden, config.n_layers)
        self.actor, self.critic = GaussianPolicy(sizes, act_dim), TwinQ(sizes)
        self.opt = make_optimizer(config.lr, 1e-8, 0.0)
        self.target_entropy = -float(act_dim)

    def init(self, key: jax.Array) -> SACState:
        ka, kc = jax.random.split(key)
        obs, act = jnp.zeros((1, self.obs_dim)), jnp.zeros((1, self.act_dim))
        critic = self.critic.init(kc, obs, act)
        return SACState(
            init_net(self.opt, self.actor.init(ka, obs)),
            init_net(self.opt, critic),
            copy_params(critic),
            init_net(self.opt, jnp.zeros(())),
        )

    def act(self, params: Any, obs: jax.Array, key: jax.Array) -> jax.Array:
        mean, log_std = self.actor.apply(params, obs)
        return sample_action(mean, log_std, key)[0]

    def update(
        self, s: SACState, batch: dict[str, jax.Array], key: jax.Array
    ) -> tuple[SACState, dict[str, jax.Array]]:
        cfg = self.config
        k1, k2 = jax.random.split(key)
        alpha = jnp.exp(s.log_alpha.params)
        mean, log_std = self.actor.apply(s.actor.params, batch["next_obs"])
        next_a, next_logp = sample_action(mean, log_std, k1)
        tq1, tq2 = self.critic.apply(s.critic_target, batch["next_obs"], next_a)
        target = batch["rew"] + cfg.discount * (1 - batch["done"]) * (
            jnp.minimum(tq1, tq2) - alpha * next_logp
        )
        target = jax.lax.stop_gradient(target)

        def critic_loss(p: Any) -> jax.Array:
            q1, q2 = self.critic.apply(p, batch["obs"], batch["act"])
            return jnp.mean((q1 - target) ** 2) + jnp.mean((q2 - target) ** 2)

        cl, cg = jax.value_and_grad(critic_loss)(s.critic.params)
        critic = apply_grads(self.opt, s.critic, cg)

        def actor_loss(p: Any) -> tuple[jax.Array, jax.Array]:
            m, ls = self.actor.apply(p, batch["obs"])
            a, logp = sample_action(m, ls, k2)
            q1, q2 = self.critic.apply(critic.params, batch["obs"], a)
            return jnp.mean(alpha * logp - jnp.minimum(q1, q2)), logp

        (al, logp), ag = jax.value_and_grad(actor_loss, has_aux=True)(s.actor.params)
        actor = apply_grads(self.opt, s.actor, ag)
        entropy_gap = jax.lax.stop_gradient(jnp.mean(logp) + self.target_entropy)
        alpha_grad = -entropy_gap  # d/dlog_alpha of -log_alpha * (logp + target_entropy)
        log_alpha = apply_grads(self.opt, s.log_alpha, alpha_grad)
        new = SACState(actor, critic, polyak(s.critic_target, critic.params, cfg.tau), log_alpha)
        return new, {"critic_loss": cl, "actor_loss": al, "alpha": alpha}


def export_snapshot(
    path: Path, actor_params: Any, act_dim: int, low: np.ndarray, high: np.ndarray
) -> Path:
    """The deterministic policy ``tanh(mean)`` as a `NumpyPolicy` file."""
    params = jax.tree_util.tree_map(np.asarray, actor_params)
    mlp = params["params"]["MLP_0"]
    last = sorted(mlp, key=lambda n: int(n.split("_")[1]))[-1]
    mlp[last] = {"kernel": mlp[last]["kernel"][:, :act_dim], "bias": mlp[last]["bias"][:act_dim]}
    obs_dim = next(iter(mlp.values()))["kernel"].shape[0]
    return export_policy(path, params, np.zeros(obs_dim), np.ones(obs_dim), low, high)


class Snapshot(NamedTuple):
    step: int
    path: Path
    eval_return: float


def train_sac(
    env_id: str, steps: int, out: Path, seed: int = 0, config: SACConfig | None = None
) -> tuple[list[Snapshot], dict[str, np.ndarray]]:
    """Train SAC for ``steps`` environment steps; return the snapshots and the time-ordered
    replay buffer (D4RL-layout arrays)."""
    from vaco.data.record import RECORD_SEED_BASE
    from vaco.export import NumpyPolicy

    cfg = config or SACConfig()
    out.mkdir(parents=True, exist_ok=True)
    obs_dim, act_dim, low, high = env_sizes(env_id)
    env = make_env(env_id)
    sac = SAC(cfg, obs_dim, act_dim)
    key = jax.random.PRNGKey(seed)
    key, k_init = jax.random.split(key)
    state = sac.init(k_init)
    update = jax.jit(sac.update)
    act = jax.jit(sac.act)
    buf = {
        k: np.zeros((steps, d), np.float32)
        for k, d in (("obs", obs_dim), ("act", act_dim), ("next_obs", obs_dim))
    }
    rew, term, tout = (
        np.zeros(steps, np.float32),
        np.zeros(steps, np.float32),
        np.zeros(steps, np.float32),
    )
    rng = np.random.default_rng(seed)
    episode = 0
    obs, _ = env.reset(seed=RECORD_SEED_BASE + episode)
    snapshots: list[Snapshot] = []
    for t in range(steps):
        if t < cfg.learning_starts:
            unit = rng.uniform(-1, 1, act_dim).astype(np.float32)
        else:
            key, k_act = jax.random.split(key)
            unit = np.asarray(act(state.actor.params, jnp.asarray(obs, jnp.float32)[None], k_act))[
                0
            ]
        a = low + (unit + 1) * 0.5 * (high - low)
        nxt, r, terminated, truncated, _ = env.step(a)
        buf["obs"][t], buf["act"][t], buf["next_obs"][t] = np.ravel(obs), a, np.ravel(nxt)
        rew[t], term[t], tout[t] = r, float(terminated), float(truncated and not terminated)
        obs = nxt
        if terminated or truncated:
            episode += 1
            obs, _ = env.reset(seed=RECORD_SEED_BASE + episode)
        if t + 1 >= cfg.learning_starts:
            idx = rng.integers(0, t + 1, cfg.batch_size)
            batch = {
                "obs": buf["obs"][idx],
                "act": 2 * (buf["act"][idx] - low) / (high - low) - 1,
                "rew": rew[idx],
                "next_obs": buf["next_obs"][idx],
                "done": term[idx],
            }
            key, k_upd = jax.random.split(key)
            state, _ = update(state, {k: jnp.asarray(v) for k, v in batch.items()}, k_upd)
        if (t + 1) % cfg.snapshot_every == 0 or t + 1 == steps:
            path = export_snapshot(
                out / f"sac_step{t + 1}.npz", state.actor.params, act_dim, low, high
            )
            policy = NumpyPolicy.load(path)
            ret = float(evaluate(policy, env_id, [seed], cfg.eval_episodes).mean())
            snapshots.append(Snapshot(t + 1, path, ret))
    env.close()
    if not (term[-1] or tout[-1]):
        tout[-1] = 1.0
    arrays = {
        "observations": buf["obs"],
        "actions": buf["act"],
        "rewards": rew,
        "next_observations": buf["next_obs"],
        "terminals": term,
        "timeouts": tout,
    }
    return snapshots, arrays
