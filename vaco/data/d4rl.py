"""Read and write the D4RL hdf5 layout, and vaco's own recorded datasets (the same layout plus
metadata attributes).

The D4RL layout has top-level datasets ``observations``, ``actions``, ``rewards``,
``terminals``, ``timeouts`` and, in some files, ``next_observations``. Other groups
(``infos/``, ``metadata/``) are ignored. vaco's files add root attributes (`VACO_ATTRS`) so
that other tools still read them as plain D4RL files.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from vaco.data.dataset import (
    TRANSITION_KEYS,
    Dataset,
    DatasetInfo,
    as_float32,
    episode_starts_from_flags,
    validate_arrays,
)
from vaco.data.domains import d4rl_eval_env, domain_of
from vaco.errors import VacoError
from vaco.io import atomic_write

REQUIRED_KEYS = ("observations", "actions", "rewards", "terminals")
VACO_FORMAT_VERSION = 1
VACO_ATTRS = ("env_id", "ref_min_score", "ref_max_score", "tier")


def read_hdf5(path: str | os.PathLike[str], env: str | None = None) -> Dataset:
    """Load a D4RL-layout hdf5 file (D4RL's own, or one vaco recorded).

    Episodes end at every ``terminals`` or ``timeouts`` row and at the end of the file, so no
    transition crosses an episode boundary. In AntMaze (found from ``env``, the file's
    ``env_id`` or its name) terminals are the rows with reward 1 and episodes end at
    timeouts only: a goal row does not bootstrap, but the trajectory goes on
    (`vaco.data.domains`). D4RL files of AntMaze, Adroit and Kitchen get their evaluation env
    from their name (`vaco.data.domains.d4rl_eval_env`); the domain's observation order is
    recorded as the one the file's columns follow (D4RL's AntMaze 29 are achieved_goal then
    observation). D4RL's own Kitchen files have 60 columns (qpos and goal), which
    FrankaKitchen-v1's 59-dimensional observation does not match: use Minari's ports there.

    When the file has ``next_observations`` every row is kept as stored. When it does not, the
    next state of row ``i`` is row ``i + 1`` of the same episode, and the last row of each
    episode is handled by why it ended:

    - a terminal row is kept: its target never bootstraps (``1 - terminal = 0``), so the next
      state is irrelevant and set to the row's own state;
    - a timed-out row (or the file's final, unfinished row) is dropped: its true successor was
      never written down, and borrowing the next episode's first state, as a naive shift
      would, bootstraps the value of the wrong state. The row before it becomes the episode's
      last and is flagged as a timeout, so the boundary stays marked. This matches what d4rl's
      ``qlearning_dataset`` does with timeouts and costs one transition per truncated episode.
    """
    path = Path(path)
    name = str(path)
    if not path.exists():
        raise VacoError(f"{name}: no such file; check the path or use a Minari id / built-in name")
    if path.is_dir() or not h5py.is_hdf5(path):
        raise VacoError(f"{name}: not an hdf5 file; give a D4RL-layout .hdf5 file")
    with h5py.File(path, "r") as f:
        for key in REQUIRED_KEYS:
            if key not in f or not isinstance(f[key], h5py.Dataset):
                raise VacoError(
                    f"{name}: missing key '{key}'; a D4RL file needs top-level "
                    f"{', '.join(REQUIRED_KEYS)} (timeouts and next_observations optional)"
                )
        raw = {key: as_float32(name, key, f[key][()]) for key in REQUIRED_KEYS}
        n = len(raw["observations"])
        raw["timeouts"] = (
            as_float32(name, "timeouts", f["timeouts"][()])
            if "timeouts" in f
            else np.zeros(n, np.float32)
        )
        has_next = "next_observations" in f
        if has_next:
            raw["next_observations"] = as_float32(
                name, "next_observations", f["next_observations"][()]
            )
        attrs = dict(f.attrs)
    validate_arrays(
        name, {**raw, "next_observations": raw.get("next_observations", raw["observations"])}
    )
    info = _info_from_attrs(name, path, attrs)
    domain = domain_of(env, info.env_id, path.name)
    if domain.terminals_from_reward:
        raw["terminals"] = (raw["rewards"] > 0).astype(np.float32)
    ends_at_terminals = domain.episodes_end_at_terminals
    if ends_at_terminals:  # else a goal row may also be the last of its trajectory
        raw["timeouts"] = np.where(raw["terminals"] > 0, 0.0, raw["timeouts"]).astype(np.float32)
    arrays = raw if has_next else _shift_next_observations(name, raw, ends_at_terminals)
    ends = arrays["terminals"] if ends_at_terminals else np.zeros_like(arrays["terminals"])
    extra = {**info.extra, "domain": domain.name, "obs_keys": domain.obs_keys}
    known = d4rl_eval_env(path.name)
    if info.env_id is None and known is not None:
        info = dataclasses.replace(info, env_id=known[0])
        extra["eval_env"] = {"id": known[0], "kwargs": known[1], "max_episode_steps": None}
    return Dataset(
        **arrays,
        episode_starts=episode_starts_from_flags(ends, arrays["timeouts"]),
        info=dataclasses.replace(info, extra=extra),
    )


def _shift_next_observations(
    name: str, raw: dict[str, np.ndarray], ends_at_terminals: bool = True
) -> dict[str, np.ndarray]:
    """Build next_observations from the following row within each episode (see `read_hdf5`).
    Without ``ends_at_terminals`` a terminal row continues into the next row (AntMaze)."""
    obs, terminals, timeouts = raw["observations"], raw["terminals"], raw["timeouts"]
    is_last = ((terminals > 0) & ends_at_terminals) | (timeouts > 0)
    is_last[-1] = True
    next_obs = np.empty_like(obs)
    next_obs[:-1] = obs[1:]
    next_obs[is_last] = obs[is_last]
    keep = ~is_last | (terminals > 0)
    new_timeouts = timeouts.copy()
    # The row before a dropped one now ends its episode: mark the cut there.
    dropped = np.flatnonzero(~keep)
    prev = dropped - 1
    prev = prev[(prev >= 0) & ~np.isin(prev, np.flatnonzero(is_last))]
    new_timeouts[prev] = 1.0
    if not keep.any():
        raise VacoError(
            f"{name}: every episode has length 1 and no next_observations; "
            "store next_observations in the file"
        )
    return {
        "observations": obs[keep],
        "actions": raw["actions"][keep],
        "rewards": raw["rewards"][keep],
        "next_observations": next_obs[keep],
        "terminals": terminals[keep],
        "timeouts": new_timeouts[keep],
    }


def _info_from_attrs(name: str, path: Path, attrs: dict[str, Any]) -> DatasetInfo:
    def get(key: str) -> Any:
        value = attrs.get(key)
        if isinstance(value, bytes):
            value = value.decode()
        if isinstance(value, np.generic):
            value = value.item()
        return value

    is_vaco = "vaco_format" in attrs
    extra = json.loads(get("metadata_json")) if "metadata_json" in attrs else {}
    ref_min, ref_max = get("ref_min_score"), get("ref_max_score")
    return DatasetInfo(
        name=name,
        env_id=get("env_id"),
        ref_min_score=None if ref_min is None else float(ref_min),
        ref_max_score=None if ref_max is None else float(ref_max),
        tier=get("tier"),
        source="vaco" if is_vaco else "d4rl",
        extra={"stem": path.stem, **extra},
    )


def write_hdf5(dataset: Dataset, path: str | os.PathLike[str]) -> Path:
    """Write ``dataset`` in vaco's D4RL layout, atomically (a temporary name, then rename).

    The file always includes ``next_observations``; metadata goes into root attributes:
    ``vaco_format``, ``env_id``, ``ref_min_score``, ``ref_max_score``, ``tier`` and a JSON
    ``metadata_json`` with everything else in ``dataset.info.extra``.
    """

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            for key in TRANSITION_KEYS:
                f.create_dataset(
                    key, data=getattr(dataset, key), compression="gzip", compression_opts=4
                )
            f.attrs["vaco_format"] = VACO_FORMAT_VERSION
            info = dataset.info
            for key in VACO_ATTRS:
                value = getattr(info, key)
                if value is not None:
                    f.attrs[key] = value
            extra = {k: v for k, v in info.extra.items() if k != "stem"}
            f.attrs["metadata_json"] = json.dumps(extra, sort_keys=True, default=str)

    return atomic_write(path, write)
