"""Record pixel datasets from DeepMind Control tasks, in V-D4RL's 84px layout.

`record_pixel_episodes` runs a policy in `vaco.envs.dmc.PixelEnv` and keeps, for every row,
the newest rendered frame with the action and reward that led to it (row 0: the first frame,
a zero action), which is V-D4RL's row convention; `vaco.data.vd4rl.write_vd4rl_hdf5` writes
them as a shard that `read_vd4rl` reads back.

The policy acts on the task's state vector (`PixelEnv.state`), as a behaviour policy trained
from states does; the frames are what the dataset keeps. The ``random`` tier's policy is
uniform in [-1, 1]. `record_pixel_sac_tiers` makes the medium and expert tiers as the zoo
makes D4RL's: one SAC run on the state env (`vaco.envs.state_env_id`), its medium snapshot
(the first to reach a third of the way from random to the final return) and its final one,
actions sampled from each.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vaco.data.pixels import EpisodeRows
from vaco.data.vd4rl import pixel_eval_env, write_vd4rl_hdf5
from vaco.envs import state_env_id
from vaco.envs.dmc import PixelEnv, parse_task
from vaco.errors import VacoError
from vaco.evaluate import one_blas_thread
from vaco.export import NumpyPolicy
from vaco.provenance import recorded_with
from vaco.recording import zoo
from vaco.recording.sac import train_sac
from vaco.seeding import Stream, reset_seed

StatePolicy = Callable[[np.ndarray, np.random.Generator], np.ndarray]
"""(the task's state vector, rng) -> an action in [-1, 1]."""
PIXEL_TIERS = ("random", "medium", "expert", "medium-expert")


def uniform_state_policy(act_dim: int) -> StatePolicy:
    return lambda state, rng: rng.uniform(-1.0, 1.0, act_dim).astype(np.float32)


def snapshot_policy(path: str | Path) -> StatePolicy:
    """A SAC snapshot acting on states, its actions sampled (as D4RL's tiers were)."""
    policy = NumpyPolicy.load(path)
    return lambda state, rng: policy.sample(state[None], rng)[0]


def record_pixel_episodes(
    task: str,
    episodes: int,
    size: int = 84,
    policy: StatePolicy | None = None,
    seed: int = 0,
    max_steps: int | None = None,
) -> list[EpisodeRows]:
    """``episodes`` episodes of ``policy`` (uniform when None) in ``task``, rendered at
    ``size``; ``max_steps`` cuts each episode short (V-D4RL's run 500 actions)."""
    env = PixelEnv(task, size=size, seed=seed)
    act = policy or uniform_state_policy(env.action_dim)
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
                    a = np.clip(act(env.state(), rng), -1.0, 1.0).astype(np.float32)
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


def write_pixel_tier(
    rows: list[EpisodeRows],
    task: str,
    tier: str,
    out: str | Path,
    size: int,
    seed: int,
    max_steps: int | None = None,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write recorded episodes as ``OUT/TASK/TIER/{size}px/0.hdf5``, with what vaco knows of
    them in the shard's `VACO_ATTR`; returns the folder (what `vaco data info` and
    ``--dataset`` take)."""
    folder = Path(out) / task / tier.replace("-", "_") / f"{size}px"
    recorded = {
        "task": task,
        "tier": tier,
        "seed": seed,
        "eval_env": pixel_eval_env(task, size, max_steps),
        "recorded_with": recorded_with(),
        **(extra or {}),
    }
    write_vd4rl_hdf5(rows, folder / "0.hdf5", recorded)
    return folder


def record_pixel_tier(
    task: str,
    tier: str,
    out: str | Path,
    episodes: int,
    size: int = 84,
    policy: StatePolicy | None = None,
    seed: int = 0,
    max_steps: int | None = None,
) -> Path:
    """Record ``episodes`` of ``policy`` (uniform when None) as one tier's folder."""
    task = "_".join(parse_task(task))
    rows = record_pixel_episodes(task, episodes, size, policy, seed, max_steps)
    return write_pixel_tier(rows, task, tier, out, size, seed, max_steps)


def record_pixel_sac_tiers(
    task: str,
    tiers: list[str],
    out: str | Path,
    episodes: int,
    size: int = 84,
    seed: int = 0,
    sac_steps: int = 100_000,
    workdir: str | Path | None = None,
    reference_episodes: int = 10,
    sac_config: Any = None,
    resume: bool = False,
    max_steps: int | None = None,
) -> dict[str, Path]:
    """Pixel tiers of ``task`` from one SAC run on its states: train in
    ``WORKDIR/behaviour`` (``resume`` continues a killed run), make a zoo entry of it in
    ``WORKDIR/zoo`` (medium and expert snapshots, their sampled and deterministic returns
    over ``reference_episodes``), and record ``episodes`` episodes per tier; medium-expert is
    the medium and expert tiers' episodes, one after the other. Returns each tier's folder."""
    unknown = [t for t in tiers if t not in PIXEL_TIERS]
    if unknown:
        raise VacoError(f"unknown pixel tier(s) {unknown}; choose from {', '.join(PIXEL_TIERS)}")
    task = "_".join(parse_task(task))
    env_id = state_env_id(task)
    work = Path(workdir) if workdir is not None else Path(out) / "behaviour" / task
    manifest: dict[str, Any] = {}
    if any(t != "random" for t in tiers):
        train_sac(env_id, sac_steps, work / "behaviour", seed, sac_config, resume)
        zoo.build_entry(
            env_id,
            work / "behaviour",
            work / "zoo",
            reference_episodes=reference_episodes,
            seed=seed,
        )
        manifest = zoo.load_entry(env_id, work / "zoo")
    entry = zoo.entry_dir(env_id, work / "zoo")
    recorded: dict[str, list[EpisodeRows]] = {}

    def rows_of(part: str) -> list[EpisodeRows]:
        if part not in recorded:
            policy = None if part == "random" else snapshot_policy(entry / manifest[part]["file"])
            recorded[part] = record_pixel_episodes(task, episodes, size, policy, seed, max_steps)
        return recorded[part]

    folders: dict[str, Path] = {}
    for tier in tiers:
        parts = ["medium", "expert"] if tier == "medium-expert" else [tier]
        extra: dict[str, Any] = {"behaviour": {"random": "uniform in [-1, 1]"}}
        if tier != "random":
            extra = {
                "behaviour": {
                    p: f"SAC on states after {manifest[p]['step']} steps, actions sampled"
                    for p in parts
                },
                "behaviour_returns": zoo.behaviour_returns(manifest, tier),
                "state_env_id": env_id,
                "sac_steps": manifest["sac_steps"],
            }
        rows = [r for p in parts for r in rows_of(p)]
        folders[tier] = write_pixel_tier(rows, task, tier, out, size, seed, max_steps, extra)
    return folders
