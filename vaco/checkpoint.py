"""Checkpoints as plain ``.npz`` archives, written atomically.

Each leaf of the state pytree is stored under its path (``policy.params.params.MLP_0...``);
a JSON document with the run's progress rides along as a string array. Loading needs no
pickle: leaves are matched by path against a freshly initialised template of the same
structure, so a checkpoint from a different algorithm or network size is refused clearly.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import jax
import numpy as np

from vaco.errors import VacoError
from vaco.io import atomic_write

PROGRESS_KEY = "__progress__"


def _leaf_names(tree: Any) -> list[str]:
    paths, _ = jax.tree_util.tree_flatten_with_path(tree)
    return [jax.tree_util.keystr(path) for path, _ in paths]


def save_checkpoint(path: str | os.PathLike[str], tree: Any, progress: dict[str, Any]) -> None:
    path = Path(path)
    leaves = jax.tree_util.tree_leaves(tree)
    arrays = {name: np.asarray(leaf) for name, leaf in zip(_leaf_names(tree), leaves, strict=True)}
    arrays[PROGRESS_KEY] = np.asarray(json.dumps(progress))
    atomic_write(path, lambda tmp: np.savez(tmp, **arrays))  # type: ignore[arg-type]


def read_progress(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The progress document stored in a checkpoint, without its arrays (the one reader of
    `PROGRESS_KEY`); a missing or unreadable file is a one-line error."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return dict(json.loads(str(data[PROGRESS_KEY])))
    except (OSError, ValueError, KeyError) as exc:
        raise VacoError(f"{path}: unreadable checkpoint ({exc}); delete it and restart") from exc


def load_checkpoint(path: str | os.PathLike[str], template: Any) -> tuple[Any, dict[str, Any]]:
    path = Path(path)
    if not path.exists():
        raise VacoError(
            f"{path}: no checkpoint; the run has not saved one yet, start it without --resume"
        )
    try:
        with np.load(path, allow_pickle=False) as data:
            stored = {k: data[k] for k in data.files}
    except (OSError, ValueError) as exc:
        raise VacoError(
            f"{path}: unreadable checkpoint ({exc}); delete it and restart the run"
        ) from exc
    progress = json.loads(str(stored.pop(PROGRESS_KEY)))
    names = _leaf_names(template)
    leaves, treedef = jax.tree_util.tree_flatten(template)
    if set(names) != set(stored):
        raise VacoError(
            f"{path}: checkpoint does not match this algorithm/config; use the run's own config"
        )
    restored = []
    for name, leaf in zip(names, leaves, strict=True):
        value = stored[name]
        if value.shape != np.shape(leaf):
            raise VacoError(
                f"{path}: checkpoint leaf {name} has shape {value.shape}, expected {np.shape(leaf)}"
            )
        dtype = leaf.dtype if hasattr(leaf, "dtype") else np.asarray(leaf).dtype
        restored.append(jax.numpy.asarray(value, dtype=dtype))
    return jax.tree_util.tree_unflatten(treedef, restored), progress
