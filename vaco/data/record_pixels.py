"""Record pixel datasets from DeepMind Control tasks, in V-D4RL's 84px layout.

`record_pixel_episodes` runs a policy in `vaco.envs.dmc.PixelEnv` and keeps, for every row,
the newest rendered frame with the action and reward that led to it (row 0: the first frame,
a zero action), which is V-D4RL's row convention; `vaco.data.vd4rl.write_vd4rl_hdf5` writes
them as a shard that `read_vd4rl` reads back. The policy sees the stacked frames; the
``random`` tier's policy is uniform in [-1, 1].
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from vaco.data.pixels import EpisodeRows
from vaco.data.vd4rl import pixel_eval_env, write_vd4rl_hdf5
from vaco.evaluate import one_blas_thread
from vaco.seeding import Stream, reset_seed

PixelPolicy = Callable[[np.ndarray, np.random.Generator], np.ndarray]
"""(stacked frames (3k, H, W) uint8, rng) -> an action in [-1, 1]."""


def uniform_pixel_policy(act_dim: int) -> PixelPolicy:
    return lambda obs, rng: rng.uniform(-1.0, 1.0, act_dim).astype(np.float32)


def record_pixel_episodes(
    task: str,
    episodes: int,
    size: int = 84,
    policy: PixelPolicy | None = None,
    seed: int = 0,
    max_steps: int | None = None,
) -> list[EpisodeRows]:
    """``episodes`` episodes of ``policy`` (uniform when None) in ``task``, rendered at
    ``size``; ``max_steps`` cuts each episode short (V-D4RL's run 500 actions)."""
    from vaco.envs.dmc import PixelEnv

    env = PixelEnv(task, size=size, seed=seed)
    act = policy or uniform_pixel_policy(env.action_dim)
    rng = np.random.default_rng(seed)
    out = []
    try:
        with one_blas_thread():
            for k in range(episodes):
                obs, _ = env.reset(seed=reset_seed(Stream.RECORD_RESET, seed, k))
                frames = [obs[-3:]]
                actions = [np.zeros(env.action_dim, np.float32)]
                rewards, discounts = [0.0], [1.0]
                while True:
                    a = np.clip(act(obs, rng), -1.0, 1.0).astype(np.float32)
                    obs, reward, terminated, truncated, _ = env.step(a)
                    frames.append(obs[-3:])
                    actions.append(a)
                    rewards.append(reward)
                    discounts.append(0.0 if terminated else 1.0)
                    cut = max_steps is not None and len(actions) > max_steps
                    if terminated or truncated or cut:
                        break
                out.append(
                    EpisodeRows(
                        np.stack(frames),
                        np.stack(actions),
                        np.asarray(rewards, np.float32),
                        np.asarray(discounts, np.float32),
                        f"{task} episode {k}",
                    )
                )
    finally:
        env.close()
    return out


def record_pixel_tier(
    task: str,
    tier: str,
    out: str | Path,
    episodes: int,
    size: int = 84,
    policy: PixelPolicy | None = None,
    seed: int = 0,
    max_steps: int | None = None,
) -> Path:
    """Record ``episodes`` and write them as ``OUT/TASK/TIER/{size}px/0.hdf5``; returns the
    folder (what `vaco data info` and ``--dataset`` take)."""
    from vaco.envs.dmc import parse_task

    domain, name = parse_task(task)
    task = f"{domain}_{name}"
    rows = record_pixel_episodes(task, episodes, size, policy, seed, max_steps)
    folder = Path(out) / task / tier.replace("-", "_") / f"{size}px"
    recorded = {
        "task": task,
        "tier": tier,
        "seed": seed,
        "eval_env": pixel_eval_env(task, size, max_steps),
    }
    write_vd4rl_hdf5(rows, folder / "0.hdf5", recorded)
    return folder
