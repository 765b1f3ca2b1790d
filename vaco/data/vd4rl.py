"""Read V-D4RL's pixel datasets in both of their layouts, into a `PixelDataset`.

V-D4RL (Lu et al., 2022) stores each DeepMind Control dataset twice, under
``main/TASK/TIER/64px`` and ``main/TASK/TIER/84px``, in the layout of the codebase that reads it:

- **64px** (Offline DreamerV2): one ``.npz`` per episode, named ``TIMESTAMP-UUID-LENGTH.npz``
  (LENGTH is the number of transitions, rows - 1), holding ``image`` (T, 64, 64, 3) uint8,
  ``action`` (T, A), ``reward`` (T,), ``discount`` (T,), ``is_first``, ``is_last`` and
  ``is_terminal`` (T,) bool. Older files lack ``is_terminal``; V-D4RL's loader derives it from
  ``discount == 0``, and so does this one.
- **84px** (DrQ+BC): hdf5 shards, each holding whole episodes of 501 rows back to back, every
  array gzip-compressed: ``observation`` (N, 3, 84, 84) uint8 channels first, ``action``,
  ``reward``, ``discount`` and ``step_type`` (0 first, 1 mid, 2 last).

In both, row ``t`` holds the action and reward that led to frame ``t``, so an episode's first
row has a zero action (`vaco.data.pixels.from_episodes` turns rows into transitions). A folder
of files is one dataset; files are read in sorted order, as V-D4RL's conversion scripts read
them. Every file is read with ``allow_pickle=False``. A broken or truncated file stops the read
with a one-line error that names it (V-D4RL's own loaders print the error and skip the file,
which silently shrinks the dataset).

V-D4RL's protocol, which the pixel environments follow (`PROTOCOL`): action repeat 2, a stack
of 3 frames, camera 0 (quadruped's is 2), episodes of 1000 simulator steps (500 actions).
"""

from __future__ import annotations

import json
import os
import re
import zipfile
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from vaco.data.dataset import DatasetInfo
from vaco.data.pixels import DMC_RETURN_SCALE, EpisodeRows, PixelDataset, from_episodes
from vaco.envs import PIXEL_ENV_ID
from vaco.envs.dmc import PROTOCOL
from vaco.errors import VacoError
from vaco.io import atomic_write

NPZ_KEYS = ("image", "action", "reward", "discount", "is_first", "is_last")
HDF5_KEYS = ("observation", "action", "reward", "discount", "step_type")
DMC_DOMAINS = (
    "acrobot", "ball_in_cup", "cartpole", "cheetah", "dog", "finger", "fish", "hopper",
    "humanoid", "humanoid_CMU", "lqr", "manipulator", "pendulum", "point_mass", "quadruped",
    "reacher", "stacker", "swimmer", "walker",
)  # fmt: skip
"""dm_control suite's domains: a folder named DOMAIN_TASK above the tier names the task."""
VACO_ATTR = "vaco"
"""Root attribute of shards vaco recorded: JSON with their task, tier and evaluation spec
(V-D4RL's own shards have none; their task and tier come from the folder names)."""


def env_id_of(task: str) -> str:
    """The Gymnasium id (Shimmy's naming) of a V-D4RL task folder: ``walker_walk`` ->
    ``dm_control/walker-walk-v0``."""
    domain, _, name = task.partition("_")
    return f"dm_control/{domain}-{name.replace('_', '-')}-v0"


def pixel_eval_env(task: str, size: int, max_steps: int | None = None) -> dict[str, Any]:
    """The stored evaluation spec of a pixel dataset (what `vaco.loop.run.eval_env_for` reads);
    ``max_steps`` cuts episodes shorter than the task's 500 actions."""
    return {
        "id": PIXEL_ENV_ID,
        "kwargs": {"task": task, "size": size},
        "max_episode_steps": max_steps,
    }


def read_vd4rl(path: str | os.PathLike[str], stack: int = PROTOCOL["frame_stack"]) -> PixelDataset:
    """Load a V-D4RL dataset folder: ``.../TASK/TIER/84px`` (hdf5 shards), ``.../64px``
    (npz episodes), or ``.../TASK/TIER`` itself, which reads its 84px folder if it has one."""
    root = Path(path)
    if not root.is_dir():
        raise VacoError(f"{root}: not a folder of V-D4RL files")
    found = _layout_dir(root)
    if found is None:
        raise VacoError(
            f"{root}: holds no V-D4RL episodes (*.npz) or shards (*.hdf5), nor a 64px or 84px "
            "folder; point at main/TASK/TIER/84px or .../64px"
        )
    folder, layout = found
    recorded: dict[str, Any] = {}
    if layout == "npz":
        episodes, frames = _read_npz_folder(folder)
    else:
        episodes, frames, recorded = _read_hdf5_folder(folder)
    info = _info(folder, layout, frames.shape[-1], recorded)
    return from_episodes(episodes, info, stack, frames)


def _layout_dir(root: Path) -> tuple[Path, str] | None:
    for folder in (root, root / "84px", root / "64px"):
        if not folder.is_dir():
            continue
        has_npz = any(folder.glob("*.npz"))
        has_hdf5 = any(folder.glob("*.hdf5"))
        if has_npz and has_hdf5:
            raise VacoError(
                f"{folder}: holds both npz episodes and hdf5 shards; keep one layout "
                "per folder (V-D4RL keeps them in 64px/ and 84px/)"
            )
        if has_npz or has_hdf5:
            return folder, "npz" if has_npz else "hdf5"
    return None


def is_dmc_task(name: str) -> bool:
    return any(name.startswith(f"{d}_") and len(name) > len(d) + 1 for d in DMC_DOMAINS)


def _info(folder: Path, layout: str, size: int, recorded: dict[str, Any]) -> DatasetInfo:
    """Task and tier from vaco's attribute when the shards have one, else from V-D4RL's
    folder names (``TASK/TIER/NNpx``)."""
    parts = folder.resolve().parts
    level = -2 if re.fullmatch(r"\d+px", folder.name) else -1
    tier = parts[level] if len(parts) > -level else None
    task = parts[level - 1] if len(parts) > 1 - level else None
    task = recorded.get("task") or (task if task and is_dmc_task(task) else None)
    tier = recorded.get("tier") or (tier.replace("_", "-") if task and tier else None)
    # evaluation renders the task as the data were (vaco.envs.dmc.PixelEnv)
    eval_env = recorded.get("eval_env") or (None if task is None else pixel_eval_env(task, size))
    return DatasetInfo(
        name=str(folder),
        env_id=env_id_of(task) if task else None,
        ref_min_score=DMC_RETURN_SCALE[0],
        ref_max_score=DMC_RETURN_SCALE[1],
        tier=tier,
        source="vaco" if recorded else "v-d4rl",
        extra={
            "layout": f"{size}px {layout}",
            "task": task,
            **PROTOCOL,
            "eval_env": eval_env,
            **({"recorded": recorded} if recorded else {}),
            **{k: recorded[k] for k in ("behaviour_returns", "recorded_with") if k in recorded},
        },
    )


def _broken(path: Path, exc: BaseException) -> VacoError:
    return VacoError(
        f"{path}: cannot read this V-D4RL file ({exc.__class__.__name__}: {exc}); it is broken "
        "or truncated: download it again, or move it out of the folder"
    )


def _npz_header(z: zipfile.ZipFile, key: str) -> tuple[tuple[int, ...], np.dtype[Any]]:
    """An array's shape and dtype from its .npy header, without decompressing the array."""
    with z.open(f"{key}.npy") as f:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(f)
        else:
            shape, _, dtype = np.lib.format.read_array_header_2_0(f)
    return shape, dtype


def _read_npz_folder(folder: Path) -> tuple[list[EpisodeRows], np.ndarray]:
    files = sorted(folder.glob("*.npz"))
    shapes = []
    for file in files:  # first pass: headers only, to place every frame once
        try:
            with zipfile.ZipFile(file) as z:
                names = {n.removesuffix(".npy") for n in z.namelist()}
                missing = [k for k in NPZ_KEYS if k not in names]
                if missing:
                    raise VacoError(
                        f"{file}: no {missing} in this episode; a V-D4RL 64px "
                        f"episode holds {', '.join(NPZ_KEYS)} and is_terminal"
                    )
                shape, dtype = _npz_header(z, "image")
        except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
            raise _broken(file, exc) from exc
        if dtype != np.uint8 or len(shape) != 4 or shape[-1] != 3:
            raise VacoError(f"{file}: image is {dtype} {shape}; V-D4RL's are uint8 (T, H, W, 3)")
        shapes.append(shape)
    total = sum(s[0] for s in shapes)
    t, h, w, c = shapes[0]
    frames = np.empty((total, c, h, w), np.uint8)
    episodes, offset = [], 0
    for file, shape in zip(files, shapes, strict=True):
        try:
            with np.load(file, allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in npz.files}
        except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
            raise _broken(file, exc) from exc
        n = shape[0]
        if shape[1:] != (h, w, c):
            raise VacoError(f"{file}: images are {shape[1:3]}, the folder's first are {(h, w)}")
        _check_rows(file, arrays, n, ("action", "reward", "discount", "is_first", "is_last"))
        if not arrays["is_first"][0] or arrays["is_first"][1:].any() or not arrays["is_last"][-1]:
            raise VacoError(
                f"{file}: is_first must mark row 0 only and is_last the final row; "
                "one npz file is one whole episode"
            )
        discount = arrays["discount"].astype(np.float32)
        if "is_terminal" in arrays:  # the flag decides; V-D4RL's loader falls back to discount
            discount = np.where(arrays["is_terminal"], 0.0, 1.0).astype(np.float32)
        view = frames[offset : offset + n]
        view[...] = arrays["image"].transpose(0, 3, 1, 2)
        episodes.append(EpisodeRows(view, arrays["action"], arrays["reward"], discount, str(file)))
        offset += n
    return episodes, frames


def _read_hdf5_folder(folder: Path) -> tuple[list[EpisodeRows], np.ndarray, dict[str, Any]]:
    files = sorted(folder.glob("*.hdf5"))
    handles: list[tuple[Path, h5py.File]] = []
    recorded: dict[str, Any] = {}
    try:
        for file in files:
            try:
                handles.append((file, h5py.File(file, "r")))
            except OSError as exc:
                raise _broken(file, exc) from exc
        total = 0
        for file, f in handles:
            missing = [k for k in HDF5_KEYS if k not in f]
            if missing:
                raise VacoError(
                    f"{file}: no {missing} in this shard; a V-D4RL 84px shard holds "
                    f"{', '.join(HDF5_KEYS)}"
                )
            obs = f["observation"]
            if obs.dtype != np.uint8 or obs.ndim != 4 or obs.shape[1] != 3:
                raise VacoError(
                    f"{file}: observation is {obs.dtype} {obs.shape}; V-D4RL's are "
                    "uint8 (N, 3, H, W), channels first"
                )
            total += obs.shape[0]
        c, h, w = handles[0][1]["observation"].shape[1:]
        if VACO_ATTR in handles[0][1].attrs:
            recorded = json.loads(handles[0][1].attrs[VACO_ATTR])
        frames = np.empty((total, c, h, w), np.uint8)
        episodes, offset = [], 0
        for file, f in handles:
            n = f["observation"].shape[0]
            if f["observation"].shape[1:] != (c, h, w):
                raise VacoError(
                    f"{file}: observations are {f['observation'].shape[1:]}, the "
                    f"folder's first are {(c, h, w)}"
                )
            try:
                f["observation"].read_direct(frames, dest_sel=np.s_[offset : offset + n])
                arrays = {k: f[k][()] for k in HDF5_KEYS if k != "observation"}
            except (OSError, ValueError) as exc:
                raise _broken(file, exc) from exc
            _check_rows(file, arrays, n, ("action", "reward", "discount", "step_type"))
            episodes += _split_shard(file, arrays, frames[offset : offset + n])
            offset += n
    finally:
        for _, f in handles:
            f.close()
    return episodes, frames, recorded


def _split_shard(
    file: Path, arrays: dict[str, np.ndarray], frames: np.ndarray
) -> list[EpisodeRows]:
    step = arrays["step_type"].astype(np.int64)
    if not np.isin(step, (0, 1, 2)).all():
        raise VacoError(
            f"{file}: step_type holds {sorted(set(step.tolist()) - {0, 1, 2})}; "
            "V-D4RL's are 0 (first), 1 (mid) and 2 (last)"
        )
    starts = np.flatnonzero(step == 0)
    if len(starts) == 0 or starts[0] != 0:
        raise VacoError(
            f"{file}: the shard does not begin an episode (step_type[0] is not 0); "
            "each V-D4RL shard holds whole episodes"
        )
    ends = np.append(starts[1:], len(step))
    episodes = []
    for begin, end in zip(starts.tolist(), ends.tolist(), strict=True):
        last = np.flatnonzero(step[begin:end] == 2)
        if len(last) != 1 or last[0] != end - begin - 1:
            raise VacoError(
                f"{file}: the episode at row {begin} does not end with one step_type "
                "2 row; the shard is truncated or its episodes are interleaved"
            )
        episodes.append(
            EpisodeRows(
                frames[begin:end],
                arrays["action"][begin:end],
                arrays["reward"][begin:end],
                arrays["discount"][begin:end],
                f"{file} (rows {begin}-{end - 1})",
            )
        )
    return episodes


def _check_rows(file: Path, arrays: dict[str, np.ndarray], n: int, keys: tuple[str, ...]) -> None:
    for key in keys:
        if len(arrays[key]) != n:
            raise VacoError(
                f"{file}: '{key}' has {len(arrays[key])} rows, the images {n}; the "
                "file is truncated or not a V-D4RL episode"
            )
    action = arrays["action"]
    if action.ndim != 2:
        raise VacoError(f"{file}: action is {action.shape}; expected (rows, action_dim)")


def write_vd4rl_hdf5(
    episodes: list[EpisodeRows],
    path: str | os.PathLike[str],
    recorded: dict[str, Any] | None = None,
) -> Path:
    """One shard in V-D4RL's 84px layout (any image size): the episodes' rows back to back,
    ``observation`` channels first, ``step_type`` 0/1/2, every array gzip-compressed, as
    V-D4RL's npz_to_hdf5 script writes them; ``recorded`` (task, tier, evaluation spec) goes
    in the `VACO_ATTR` root attribute. Written whole or not at all."""
    arrays = {
        "action": np.concatenate([ep.actions for ep in episodes]).astype(np.float32),
        "discount": np.concatenate([ep.discounts for ep in episodes]).astype(np.float32),
        "observation": np.concatenate([ep.frames for ep in episodes]),
        "reward": np.concatenate([ep.rewards for ep in episodes]).astype(np.float32),
        "step_type": np.concatenate(
            [np.r_[0, np.ones(len(ep.frames) - 2), 2].astype(np.float32) for ep in episodes]
        ),
    }

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            for key, value in arrays.items():
                f.create_dataset(key, data=value, compression="gzip")
            if recorded:
                f.attrs[VACO_ATTR] = json.dumps(recorded)

    return atomic_write(path, write)
