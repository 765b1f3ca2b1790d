"""Shared fixtures: files in the exact real layouts, written by the tests themselves."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

TINY = {"hidden": "32", "batch_size": "64"}


def write_d4rl_file(
    path: Path,
    episode_lengths: list[int],
    timeout_eps: set[int],
    *,
    obs_dim: int = 3,
    act_dim: int = 2,
    next_obs: bool = False,
    dtype: type = np.float32,
    extras: bool = True,
) -> dict[str, np.ndarray]:
    """A D4RL-layout file: episodes back to back; episodes in ``timeout_eps`` end by timeout,
    the others by termination (the last episode may be cut by the file's end if listed in
    neither). Observations encode (episode, step) so tests can check every transition."""
    obs, acts, rews, terms, touts, nxt = [], [], [], [], [], []
    for e, length in enumerate(episode_lengths):
        for t in range(length + 1):
            o = np.full(obs_dim, 100 * e + t, dtype=np.float64)
            if t < length:
                obs.append(o)
                acts.append(np.full(act_dim, 0.01 * t))
                rews.append(float(e + 1))
                last = t == length - 1
                terms.append(last and e not in timeout_eps)
                touts.append(last and e in timeout_eps)
            if t > 0:
                nxt.append(o)
    data = {
        "observations": np.asarray(obs, dtype),
        "actions": np.asarray(acts, dtype),
        "rewards": np.asarray(rews, dtype),
        "terminals": np.asarray(terms, bool),
        "timeouts": np.asarray(touts, bool),
    }
    if next_obs:
        data["next_observations"] = np.asarray(nxt, dtype)
    with h5py.File(path, "w") as f:
        for key, value in data.items():
            f.create_dataset(key, data=value)
        if extras:
            f.create_dataset("infos/qpos", data=np.zeros((len(obs), 2)))
            f.create_group("metadata").attrs["algorithm"] = "SAC"
    return data


@pytest.fixture
def d4rl_file(tmp_path: Path) -> Path:
    path = tmp_path / "hopper_medium-v2.hdf5"
    write_d4rl_file(path, [4, 3, 5], timeout_eps={1})
    return path
