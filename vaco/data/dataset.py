"""The one in-memory dataset type every reader produces and every algorithm consumes.

This module owns the array layout and its invariants (float32 arrays of equal length, episode
boundaries, finite values). It must not know where the data came from: readers live in
`vaco.data.d4rl` and `vaco.data.minari_io`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Self

import numpy as np

from vaco.errors import VacoError

TRANSITION_KEYS = (
    "observations",
    "actions",
    "rewards",
    "next_observations",
    "terminals",
    "timeouts",
)
"""The per-transition arrays of a `Dataset`, in D4RL's names."""


@dataclass(frozen=True)
class DatasetInfo:
    """Where a dataset came from and how to score policies trained on it."""

    name: str
    """A short identity: the file path, Minari id or built-in name."""
    env_id: str | None = None
    """Gymnasium id of the environment that generated the data, if known."""
    ref_min_score: float | None = None
    """Return of a random policy (D4RL convention), if known."""
    ref_max_score: float | None = None
    """Return of an expert policy (D4RL convention), if known."""
    tier: str | None = None
    """Data-quality tier such as ``medium`` or ``expert``, if known."""
    source: str = "unknown"
    """Which reader built it: ``d4rl``, ``vaco``, ``minari`` or ``builtin``."""
    extra: dict[str, Any] = field(default_factory=dict)
    """Any further metadata (how it was recorded, seeds, behaviour policy)."""


class Episodes:
    """What a dataset of transitions grouped into episodes has, whatever its observations are
    (`Dataset`'s state vectors, `vaco.data.pixels.PixelDataset`'s frame stacks): sizes,
    episode lengths, returns and ids, and the summary `vaco data info` prints."""

    actions: np.ndarray
    rewards: np.ndarray
    terminals: np.ndarray
    timeouts: np.ndarray
    episode_starts: np.ndarray
    info: DatasetInfo

    @property
    def n_transitions(self) -> int:
        return int(len(self.rewards))

    @property
    def n_episodes(self) -> int:
        return int(len(self.episode_starts))

    @property
    def act_dim(self) -> int:
        return int(self.actions.shape[1])

    @property
    def episode_lengths(self) -> np.ndarray:
        ends = np.append(self.episode_starts[1:], self.n_transitions)
        return (ends - self.episode_starts).astype(np.int64)

    @property
    def episode_returns(self) -> np.ndarray:
        """Undiscounted return of each episode, summed over the transitions kept."""
        return np.add.reduceat(self.rewards.astype(np.float64), self.episode_starts)

    @property
    def episode_ids(self) -> np.ndarray:
        """For each transition, the index of its episode."""
        return np.repeat(np.arange(self.n_episodes), self.episode_lengths)

    def replace(self, **changes: Any) -> Self:
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    def summarize(self, shape: dict[str, Any]) -> dict[str, Any]:
        """The summary, with ``shape`` (the observations' size) after the episode count."""
        returns, extra = self.episode_returns, self.info.extra or {}
        return {
            "name": self.info.name,
            "source": self.info.source,
            "env_id": self.info.env_id,
            "tier": self.info.tier,
            "transitions": self.n_transitions,
            "episodes": self.n_episodes,
            **shape,
            "act_dim": self.act_dim,
            "return_min": float(returns.min()),
            "return_mean": float(returns.mean()),
            "return_max": float(returns.max()),
            "ref_min_score": self.info.ref_min_score,
            "ref_max_score": self.info.ref_max_score,
            "terminals": int(self.terminals.sum()),
            "timeouts": int(self.timeouts.sum()),
            **({"recorded_with": extra["recorded_with"]} if "recorded_with" in extra else {}),
        }


@dataclass(frozen=True)
class Dataset(Episodes):
    """Transitions ``(s, a, r, s', terminal, timeout)`` grouped into episodes.

    ``terminals`` marks true terminations (no bootstrapping past them); ``timeouts`` marks
    truncations (the episode was cut, the state was not terminal). ``episode_starts`` holds the
    index of each episode's first transition, in order; an episode runs to the next start.
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: np.ndarray
    terminals: np.ndarray
    timeouts: np.ndarray
    episode_starts: np.ndarray
    info: DatasetInfo

    def __post_init__(self) -> None:
        validate_arrays(
            self.info.name,
            {
                "observations": self.observations,
                "actions": self.actions,
                "rewards": self.rewards,
                "next_observations": self.next_observations,
                "terminals": self.terminals,
                "timeouts": self.timeouts,
            },
        )
        starts = self.episode_starts
        if starts.ndim != 1 or len(starts) == 0 or starts[0] != 0 or np.any(np.diff(starts) <= 0):
            raise VacoError(
                f"{self.info.name}: episode_starts must begin at 0 and increase strictly; "
                "rebuild the dataset with vaco's readers"
            )
        if starts[-1] >= len(self.rewards):
            raise VacoError(f"{self.info.name}: an episode starts past the last transition")

    @property
    def obs_dim(self) -> int:
        return int(self.observations.shape[1])

    def summary(self) -> dict[str, Any]:
        """The facts `vaco data info` prints."""
        return self.summarize({"obs_dim": self.obs_dim})


def best_episode_ids(returns: np.ndarray, fraction: float) -> np.ndarray:
    """The indices, in order, of the ``fraction`` (at least one) of episodes with the highest
    ``returns``; ties at the cut keep the earlier episode."""
    if not 0.0 < fraction <= 1.0:
        raise VacoError(f"the fraction of episodes to keep must be in (0, 1] (got {fraction})")
    count = max(1, int(fraction * len(returns)))
    return np.sort(np.argsort(-np.asarray(returns), kind="stable")[:count])


def rows_of_episodes(episodes: Episodes, keep: np.ndarray) -> np.ndarray:
    """For each transition of ``episodes``, whether its episode is one of ``keep``."""
    kept = np.zeros(episodes.n_episodes, dtype=bool)
    kept[keep] = True
    return kept[episodes.episode_ids]


def best_episodes(dataset: Dataset, fraction: float) -> Dataset:
    """The episodes of ``dataset`` with the highest undiscounted returns, ``fraction`` of them
    (at least one, counted in episodes), in their original order: the data of "10% BC" as
    CORL's any_percent_bc at discount 1 selects it (the Decision Transformer paper's %BC
    counts its fraction in transitions). Ties at the cut keep the earlier episode.
    ``info.extra`` records where the rows came from."""
    keep = best_episode_ids(dataset.episode_returns, fraction)
    rows = rows_of_episodes(dataset, keep)
    starts = np.concatenate([[0], np.cumsum(dataset.episode_lengths[keep])[:-1]])
    extra = {
        **dataset.info.extra,
        "filtered_from": dataset.info.name,
        "best_episodes": {"fraction": fraction, "episodes": len(keep), "of": dataset.n_episodes},
    }
    arrays = {key: getattr(dataset, key)[rows] for key in TRANSITION_KEYS}
    return dataset.replace(
        **arrays,
        episode_starts=starts.astype(np.int64),
        info=dataclasses.replace(dataset.info, extra=extra),
    )


def validate_arrays(name: str, arrays: dict[str, np.ndarray]) -> None:
    """Check shapes, lengths and finiteness; raise a one-line `VacoError` on the first problem."""
    obs, act = arrays["observations"], arrays["actions"]
    n = len(obs)
    if n == 0:
        raise VacoError(
            f"{name}: the dataset is empty (0 transitions); record or choose a non-empty one"
        )
    expected_ndim = {
        "observations": 2,
        "actions": 2,
        "next_observations": 2,
        "rewards": 1,
        "terminals": 1,
        "timeouts": 1,
    }
    for key, arr in arrays.items():
        want = expected_ndim[key]
        if arr.ndim != want:
            raise VacoError(
                f"{name}: '{key}' has shape {arr.shape}, expected {want} dimension(s); "
                "flatten observations to vectors and give scalars per step for rewards and flags"
            )
        if len(arr) != n:
            raise VacoError(
                f"{name}: '{key}' has {len(arr)} rows but 'observations' has {n}; "
                "every array must have one row per transition"
            )
        if arr.dtype != np.float32:
            raise VacoError(f"{name}: '{key}' must be float32 after loading (got {arr.dtype})")
        if not np.all(np.isfinite(arr)):
            bad = int(np.argmax(~np.isfinite(arr).reshape(len(arr), -1).all(axis=1)))
            raise VacoError(
                f"{name}: '{key}' contains NaN or inf (first at row {bad}); "
                "clean or drop those transitions before training"
            )
    if arrays["next_observations"].shape[1] != obs.shape[1]:
        raise VacoError(f"{name}: 'next_observations' and 'observations' differ in width")
    del act


def as_float32(name: str, key: str, value: Any) -> np.ndarray:
    """Cast one stored array to float32, squeezing a trailing singleton for per-step scalars."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiub":
        raise VacoError(f"{name}: '{key}' has non-numeric dtype {arr.dtype}; store numbers")
    if key in ("rewards", "terminals", "timeouts") and arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if key in ("observations", "actions", "next_observations") and arr.ndim == 1:
        arr = arr[:, None]
    return arr.astype(np.float32)


def episode_starts_from_flags(terminals: np.ndarray, timeouts: np.ndarray) -> np.ndarray:
    """Episode start indices, where an episode ends at any terminal or timeout row."""
    ends = np.flatnonzero((terminals > 0) | (timeouts > 0))
    starts = np.concatenate([[0], ends + 1])
    return starts[starts < len(terminals)].astype(np.int64)


def check_env_compat(dataset: Any, obs_dim: int, act_dim: int, env_id: str) -> None:
    """Raise if the dataset's observation or action width differs from the environment's
    (``dataset``: anything with ``obs_dim``, ``act_dim`` and ``info``, pixel datasets too)."""
    if dataset.obs_dim != obs_dim or dataset.act_dim != act_dim:
        raise VacoError(
            f"{dataset.info.name}: dataset has obs/act sizes {dataset.obs_dim}/{dataset.act_dim} "
            f"but environment {env_id} has {obs_dim}/{act_dim}; pass the matching --env"
        )
