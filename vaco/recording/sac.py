"""Soft actor-critic (Haarnoja et al., 2018) on vaco's networks, for training behaviour
policies online and keeping snapshots along the way, as D4RL's datasets were made.

`train_sac` steps one environment, stores every transition in a replay buffer that keeps
time order (so a prefix of it is D4RL's medium-replay), and after ``learning_starts`` makes one
update per environment step, ``train_every`` of them at a time in one compiled `lax.scan`
(SB3's ``train_freq = gradient_steps = train_every``; with 8, Hopper-v5 training ran 184
environment steps/s on a 2-core CPU against 118 with one call per step, see
`benchmarks/behaviour.py`). Every ``snapshot_every`` steps it exports the Gaussian actor
(`vaco.export` format, so `NumpyPolicy` runs it and samples from it) and evaluates its
deterministic action.

Runs survive being killed: at the first episode end after every ``checkpoint_every`` steps it
writes ``checkpoint.npz`` (networks, optimisers, both random streams, the buffer so far), and
``resume=True`` continues from it. A checkpoint is taken only between episodes, so the resumed
run resets the environment exactly where the uninterrupted run did and gives the same numbers.

Update (pure): critic on ``r + gamma (1 - d) (min Q'(s', a') - alpha log pi(a'|s'))``;
actor on ``alpha log pi(a|s) - min Q(s, a)``; temperature on
``-log_alpha (log pi + target_entropy)`` with ``target_entropy = -act_dim``.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from vaco.algos.base import Net, apply_grads, copy_params, init_net, make_optimizer, polyak
from vaco.checkpoint import load_checkpoint, read_progress, save_checkpoint
from vaco.data.dataset import TRANSITION_KEYS
from vaco.data.sampling import Batch
from vaco.envs.make import env_sizes, make_env
from vaco.errors import VacoError
from vaco.evaluate import evaluate
from vaco.export import NumpyPolicy, export_policy
from vaco.io import write_json, write_text
from vaco.nets import LOG_STD_MAX, LOG_STD_MIN, GaussianPolicy, TwinQ, hidden_sizes, sample_action
from vaco.provenance import commit_id
from vaco.seeding import Stream, reset_seed


@dataclass(frozen=True)
class SACConfig:
    hidden: int = 256
    n_layers: int = 3
    lr: float = 3e-4
    discount: float = 0.99
    tau: float = 0.005
    batch_size: int = 256
    learning_starts: int = 5000
    train_every: int = 8
    snapshot_every: int = 10_000
    checkpoint_every: int = 20_000
    eval_episodes: int = 10

    @classmethod
    def for_steps(cls, steps: int, hidden: int = 256) -> SACConfig:
        """The config for a run of ``steps`` environment steps, as `vaco data record` and
        `vaco data zoo train` both use it: 5000 random steps first and a snapshot every 10k
        steps (D4RL's cadence), both shrunk for short runs (half the run, a twentieth)."""
        base = cls(hidden=hidden)
        return dataclasses.replace(
            base,
            learning_starts=max(base.batch_size, min(base.learning_starts, steps // 2)),
            snapshot_every=max(1, min(base.snapshot_every, steps // 20)),
        )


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
        self, s: SACState, batch: Batch, key: jax.Array
    ) -> tuple[SACState, dict[str, jax.Array]]:
        cfg = self.config
        k1, k2 = jax.random.split(key)
        alpha = jnp.exp(s.log_alpha.params)
        mean, log_std = self.actor.apply(s.actor.params, batch.next_observations)
        next_a, next_logp = sample_action(mean, log_std, k1)
        tq1, tq2 = self.critic.apply(s.critic_target, batch.next_observations, next_a)
        target = batch.rewards + cfg.discount * (1 - batch.terminals) * (
            jnp.minimum(tq1, tq2) - alpha * next_logp
        )
        target = jax.lax.stop_gradient(target)

        def critic_loss(p: Any) -> jax.Array:
            q1, q2 = self.critic.apply(p, batch.observations, batch.actions)
            return jnp.mean((q1 - target) ** 2) + jnp.mean((q2 - target) ** 2)

        cl, cg = jax.value_and_grad(critic_loss)(s.critic.params)
        critic = apply_grads(self.opt, s.critic, cg)

        def actor_loss(p: Any) -> tuple[jax.Array, jax.Array]:
            m, ls = self.actor.apply(p, batch.observations)
            a, logp = sample_action(m, ls, k2)
            q1, q2 = self.critic.apply(critic.params, batch.observations, a)
            return jnp.mean(alpha * logp - jnp.minimum(q1, q2)), logp

        (al, logp), ag = jax.value_and_grad(actor_loss, has_aux=True)(s.actor.params)
        actor = apply_grads(self.opt, s.actor, ag)
        entropy_gap = jax.lax.stop_gradient(jnp.mean(logp) + self.target_entropy)
        alpha_grad = -entropy_gap  # d/dlog_alpha of -log_alpha * (logp + target_entropy)
        log_alpha = apply_grads(self.opt, s.log_alpha, alpha_grad)
        new = SACState(actor, critic, polyak(s.critic_target, critic.params, cfg.tau), log_alpha)
        return new, {"critic_loss": cl, "actor_loss": al, "alpha": alpha}

    def update_many(
        self, s: SACState, batches: Batch, key: jax.Array
    ) -> tuple[SACState, dict[str, jax.Array]]:
        """One update per leading row of ``batches``, in order; the last update's metrics."""
        keys = jax.random.split(key, batches.observations.shape[0])

        def body(state: SACState, xs: Any) -> tuple[SACState, dict[str, jax.Array]]:
            return self.update(state, xs[0], xs[1])

        s, metrics = jax.lax.scan(body, s, (batches, keys))
        return s, jax.tree_util.tree_map(lambda m: m[-1], metrics)


def export_snapshot(path: Path, actor_params: Any, low: np.ndarray, high: np.ndarray) -> Path:
    """The Gaussian actor as a `NumpyPolicy` file (deterministic call: ``tanh(mean)``)."""
    params = jax.tree_util.tree_map(np.asarray, actor_params)
    obs_dim = next(iter(params["params"]["MLP_0"].values()))["kernel"].shape[0]
    return export_policy(
        path, params, np.zeros(obs_dim), np.ones(obs_dim), low, high, (LOG_STD_MIN, LOG_STD_MAX)
    )


class Snapshot(NamedTuple):
    step: int
    path: Path
    eval_return: float


def _empty_buffer(steps: int, obs_dim: int, act_dim: int) -> dict[str, np.ndarray]:
    width = {"observations": obs_dim, "actions": act_dim, "next_observations": obs_dim}
    return {
        k: np.zeros((steps, width[k]) if k in width else steps, np.float32) for k in TRANSITION_KEYS
    }


def train_sac(
    env_id: str,
    steps: int,
    out: Path,
    seed: int = 0,
    config: SACConfig | None = None,
    resume: bool = False,
    log: Callable[[str], None] | None = None,
) -> tuple[list[Snapshot], dict[str, np.ndarray]]:
    """Train SAC for ``steps`` environment steps in ``out``; return the snapshots and the
    time-ordered replay buffer (D4RL-layout arrays).

    ``out`` receives ``snapshots/step{N}.npz``, ``progress.jsonl`` (one line per snapshot) and
    ``checkpoint.npz``; with ``resume`` an existing checkpoint is continued, also to more steps
    than the run first had (the same as a run started with that many).
    """
    cfg = config or SACConfig()
    if cfg.learning_starts < cfg.batch_size or cfg.train_every < 1:
        raise VacoError("SAC needs learning_starts >= batch_size and train_every >= 1")
    (out / "snapshots").mkdir(parents=True, exist_ok=True)
    obs_dim, act_dim, low, high = env_sizes(env_id)
    env = make_env(env_id)
    sac = SAC(cfg, obs_dim, act_dim)
    update = jax.jit(sac.update_many)
    act = jax.jit(sac.act)
    settings = {"env_id": env_id, "steps": steps, "seed": seed, "config": asdict(cfg)}
    ckpt_path = out / "checkpoint.npz"
    resumed_commits: list[str] = []
    if resume and ckpt_path.exists():
        saved = read_progress(ckpt_path)
        if {**saved["settings"], "steps": steps} != settings or steps < saved["t"]:
            raise VacoError(
                f"{ckpt_path}: saved by a run with other settings; resume with the same "
                "environment, seed and config (and at least as many steps), or use a new --out"
            )
        template = (
            sac.init(jax.random.PRNGKey(0)),
            jax.random.PRNGKey(0),
            _empty_buffer(saved["settings"]["steps"], obs_dim, act_dim),
        )
        (state, key, saved_buf), progress = load_checkpoint(ckpt_path, template)
        # More steps than the run first had: the buffer grows; nothing else depends on it.
        buf = _empty_buffer(steps, obs_dim, act_dim)
        for k, v in saved_buf.items():
            buf[k][: progress["t"]] = np.asarray(v)[: progress["t"]]
        rng = np.random.default_rng()
        rng.bit_generator.state = progress["numpy_rng"]
        t0, episode, commit = progress["t"], progress["episode"], progress["commit"]
        resumed_commits = [*progress.get("resumed_commits", []), commit_id()]
        snapshots = [
            Snapshot(n, out / "snapshots" / f"step{n}.npz", r) for n, r in progress["snapshots"]
        ]
        lines = (out / "progress.jsonl").read_text().splitlines()
        kept = [line for line in lines if json.loads(line)["step"] <= t0]
        write_text(out / "progress.jsonl", "".join(line + "\n" for line in kept))
    else:
        key = jax.random.PRNGKey(seed)
        key, k_init = jax.random.split(key)
        state = sac.init(k_init)
        buf = _empty_buffer(steps, obs_dim, act_dim)
        rng = np.random.default_rng(seed)
        t0, episode, commit, snapshots = 0, 0, commit_id(), []
        (out / "progress.jsonl").unlink(missing_ok=True)
    obs, _ = env.reset(seed=reset_seed(Stream.SAC_RESET, seed, episode))
    last_ckpt, started = t0, time.perf_counter()
    unit_act = lambda a: 2 * (a - low) / (high - low) - 1  # noqa: E731
    for t in range(t0, steps):
        if t < cfg.learning_starts:
            unit = rng.uniform(-1, 1, act_dim).astype(np.float32)
        else:
            key, k_act = jax.random.split(key)
            obs_in = jnp.asarray(obs, jnp.float32).reshape(1, -1)
            unit = np.asarray(act(state.actor.params, obs_in, k_act))[0]
        a = low + (unit + 1) * 0.5 * (high - low)
        nxt, r, terminated, truncated, _ = env.step(a)
        buf["observations"][t], buf["actions"][t] = np.ravel(obs), a
        buf["next_observations"][t], buf["rewards"][t] = np.ravel(nxt), r
        buf["terminals"][t] = float(terminated)
        buf["timeouts"][t] = float(truncated and not terminated)
        obs, done = nxt, terminated or truncated
        if done:
            episode += 1
            obs, _ = env.reset(seed=reset_seed(Stream.SAC_RESET, seed, episode))
        if t + 1 >= cfg.learning_starts and (t + 1) % cfg.train_every == 0:
            idx = rng.integers(0, t + 1, (cfg.train_every, cfg.batch_size))
            batch = Batch(
                observations=jnp.asarray(buf["observations"][idx]),
                actions=jnp.asarray(unit_act(buf["actions"][idx])),
                rewards=jnp.asarray(buf["rewards"][idx]),
                next_observations=jnp.asarray(buf["next_observations"][idx]),
                terminals=jnp.asarray(buf["terminals"][idx]),
            )
            key, k_upd = jax.random.split(key)
            state, _ = update(state, batch, k_upd)
        if (t + 1) % cfg.snapshot_every == 0 or t + 1 == steps:
            path = export_snapshot(
                out / "snapshots" / f"step{t + 1}.npz", state.actor.params, low, high
            )
            ret = float(
                evaluate(NumpyPolicy.load(path), env_id, [seed], cfg.eval_episodes).returns.mean()
            )
            snapshots.append(Snapshot(t + 1, path, ret))
            rate = (t + 1 - t0) / (time.perf_counter() - started)
            line = {"step": t + 1, "eval_return": ret, "steps_per_s": rate}
            with open(out / "progress.jsonl", "a", encoding="utf-8") as f:
                f.write(json.dumps(line) + "\n")
            if log:
                log(f"step {t + 1}: return {ret:.1f} ({rate:.0f} steps/s)")
        if done and t + 1 - last_ckpt >= cfg.checkpoint_every and t + 1 < steps:
            progress = {
                "settings": settings,
                "t": t + 1,
                "episode": episode,
                "commit": commit,
                "resumed_commits": resumed_commits,
                "numpy_rng": rng.bit_generator.state,
                "snapshots": [(s.step, s.eval_return) for s in snapshots],
            }
            save_checkpoint(ckpt_path, (state, key, buf), progress)
            last_ckpt = t + 1
    env.close()
    if not (buf["terminals"][-1] or buf["timeouts"][-1]):
        buf["timeouts"][-1] = 1.0
    write_json(
        out / "run.json",
        {
            **settings,
            "commit": commit,
            "resumed_commits": resumed_commits,
            "snapshots": [(s.step, s.eval_return) for s in snapshots],
        },
    )
    return snapshots, buf
