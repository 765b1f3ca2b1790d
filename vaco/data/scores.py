"""D4RL-style normalised scores: ``100 * (return - ref_min) / (ref_max - ref_min)``.

Reference scores come from, in order: an explicit override, the dataset's own metadata, then
`D4RL_REFERENCE_SCORES` (d4rl's infos.py), matched on the environment family in the name.
"""

from __future__ import annotations

import re

import numpy as np

from vaco.data.dataset import DatasetInfo
from vaco.errors import VacoError

D4RL_REFERENCE_SCORES: dict[str, tuple[float, float]] = {
    "hopper": (-20.272305, 3234.3),
    "halfcheetah": (-280.178953, 12135.0),
    "walker2d": (1.629008, 4592.3),
    "ant": (-325.6, 3879.7),
    "antmaze": (0.0, 1.0),
    "pen": (96.262799, 3076.8331017826877),
    "door": (-56.512833, 2880.5693087298737),
    "hammer": (-274.856578, 12794.134825156867),
    "relocate": (-6.425911, 4233.877797728884),
    "kitchen": (0.0, 4.0),
}

_TOKEN_PREFIXES = ("adroithand", "franka")


def env_family(name: str | None) -> str | None:
    """The D4RL family (``hopper``, ``antmaze``...) a dataset or env name belongs to.

    Matches whole name parts (``hopper-medium-v2``, ``mujoco/hopper/expert-v0``,
    ``AntMaze_UMaze-v4``, ``AdroitHandPen-v1``) so that ``InvertedPendulum`` is not ``pen``.
    """
    if not name:
        return None
    for token in re.split(r"[-_/. ]+", name.lower()):
        for prefix in _TOKEN_PREFIXES:
            token = token.removeprefix(prefix)
        if token.startswith("antmaze"):
            return "antmaze"
        if token in D4RL_REFERENCE_SCORES:
            return token
    return None


def reference_scores(
    info: DatasetInfo, override: tuple[float, float] | None = None
) -> tuple[float, float] | None:
    """``(ref_min, ref_max)`` for scoring runs on this dataset, or None when unknown."""
    if override is not None:
        return override
    if info.ref_min_score is not None and info.ref_max_score is not None:
        return info.ref_min_score, info.ref_max_score
    for name in (info.env_id, info.name, str(info.extra.get("stem", ""))):
        family = env_family(name)
        if family is not None:
            return D4RL_REFERENCE_SCORES[family]
    return None


def normalized_score(returns: np.ndarray | float, ref: tuple[float, float]) -> np.ndarray:
    ref_min, ref_max = ref
    if ref_max == ref_min:
        raise VacoError(
            f"reference scores are equal ({ref_min}); give distinct --ref-min/--ref-max"
        )
    return 100.0 * (np.asarray(returns, np.float64) - ref_min) / (ref_max - ref_min)
