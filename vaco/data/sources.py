"""Resolve a dataset SPEC (an hdf5 path, a V-D4RL folder, a built-in name or a Minari id)
to a `Dataset` (or a `PixelDataset`, for pixels)."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vaco.data.d4rl import read_hdf5
from vaco.data.dataset import Dataset, DatasetInfo
from vaco.data.minari_io import is_local_minari_id, read_minari
from vaco.data.pixels import PixelDataset
from vaco.data.vd4rl import read_vd4rl
from vaco.envs import projectile
from vaco.errors import VacoError


def _projectile(
    name: str,
    arrays: dict[str, np.ndarray],
    tier: str,
    how: str,
    seed: int,
    extra: dict[str, Any] | None = None,
) -> Dataset:
    return Dataset(
        **arrays,
        episode_starts=np.arange(len(arrays["rewards"]), dtype=np.int64),
        info=DatasetInfo(
            name=name,
            env_id=projectile.PROJECTILE_ENV_ID,
            ref_min_score=0.0,
            ref_max_score=projectile.mean_optimal_distance(),
            tier=tier,
            source="builtin",
            extra={"seed": seed, "how": how, **(extra or {})},
        ),
    )


def projectile_dataset(seed: int = 0) -> Dataset:
    """The paper's projectile dataset (Appendix I): 500 heights x 4 random angles."""
    how = "500 uniform heights x 4 uniform angles (paper, Appendix I)"
    return _projectile("projectile", projectile.projectile_arrays(seed=seed), "random", how, seed)


def projectile_medium_expert(seed: int = 0) -> Dataset:
    """Projectile data of known quality: half expert launches, half medium (see
    `vaco.envs.projectile.medium_expert_arrays`)."""
    how = "500 uniform heights x (2 optimal-angle + 2 optimal+20deg launches), 2deg noise"
    arrays = projectile.medium_expert_arrays(seed=seed)
    cycle = {"tier_cycle": list(projectile.MEDIUM_EXPERT_CYCLE)}
    return _projectile("projectile-medium-expert", arrays, "medium-expert", how, seed, cycle)


BUILTIN_DATASETS: dict[str, Callable[[], Dataset]] = {
    "projectile": projectile_dataset,
    "projectile-medium-expert": projectile_medium_expert,
}


def load_dataset(spec: str, download: bool = True, env: str | None = None) -> Dataset:
    """Load ``spec``: a built-in name, a path to a D4RL-layout hdf5 file, or a Minari id.
    ``env``, the evaluation env a run names, also tells the readers the domain. A pixel
    dataset is refused here (the state-based algorithms cannot read it): see `load_any`."""
    dataset = load_any(spec, download, env)
    if isinstance(dataset, PixelDataset):
        raise VacoError(
            f"{spec}: a pixel dataset (V-D4RL); vaco's algorithms train on state vectors only "
            "so far: `vaco data info` reads it, training from pixels is not available yet"
        )
    return dataset


def load_any(spec: str, download: bool = True, env: str | None = None) -> Dataset | PixelDataset:
    """`load_dataset`, and also a V-D4RL folder (``main/TASK/TIER/84px`` or ``64px``)."""
    if spec in BUILTIN_DATASETS:
        return BUILTIN_DATASETS[spec]()
    path = Path(spec)
    if path.is_dir():  # V-D4RL's folders; read_vd4rl says what a folder lacks
        return read_vd4rl(path)
    if re.fullmatch(r"\d+px", path.name):
        raise VacoError(f"{spec}: no such folder; a V-D4RL dataset is main/TASK/TIER/84px")
    if path.exists() or path.suffix in (".hdf5", ".h5"):
        return read_hdf5(path, env)
    if is_local_minari_id(spec):
        return read_minari(spec, download=False, env=env)
    if "/" in spec or "-v" in spec:
        return read_minari(spec, download=download, env=env)
    raise VacoError(
        f"{spec}: not a file, a built-in dataset ({', '.join(BUILTIN_DATASETS)}) or a Minari id; "
        "check the spelling"
    )
