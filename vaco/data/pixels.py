"""Pixel datasets: every frame stored once, as uint8; frame stacks and next observations are
built by index.

A `PixelDataset` keeps one array of frames, ``(F, C, H, W)`` uint8, channels first as DrQ+BC
reads them, holding each episode's frames back to back. Transition ``t`` goes from frame
``frame_index[t]`` to frame ``frame_index[t] + 1``. Its observation is the stack of that
frame and the ``stack - 1`` frames before it. Near an episode's start, the stack repeats the
episode's first frame (``first_frame[t]``), as DrQ+BC's loader fills its deque. So a
100k-transition 84px dataset costs its frames (about 2.1 GB), not three copies of a stacked
observation and three more of the next one. `gather_stacks` builds stacks from frame indices
with NumPy or inside compiled code (`vaco.data.sampling.sample_pixel_batch`).

`from_episodes` converts episodes in V-D4RL's row convention, where row ``t`` holds frame
``t`` with the action and reward that led to it (the first row has a zero action), into
transitions: transition ``t`` takes row ``t + 1``'s action, reward and discount.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from vaco.data.dataset import DatasetInfo, Episodes
from vaco.envs.dmc import FRAME_STACK
from vaco.errors import VacoError

DMC_RETURN_SCALE = (0.0, 1000.0)
"""A DeepMind Control episode's return lies in [0, 1000]; V-D4RL's scores are return / 10,
which `vaco.data.scores.normalized_score` gives with these as the reference scores."""


class EpisodeRows(NamedTuple):
    """One episode in V-D4RL's row convention: row ``t`` holds frame ``t`` and the action,
    reward and discount that led to it (row 0's action is zero and its reward is not used)."""

    frames: np.ndarray
    """(T, C, H, W) uint8."""
    actions: np.ndarray
    rewards: np.ndarray
    discounts: np.ndarray
    source: str
    """Where the episode came from (a file, with a row offset for shards), for errors."""


def stack_indices(newest: Any, first: Any, stack: int, xp: Any = np) -> Any:
    """Frame indices of each stack, oldest first: ``newest - stack + 1 .. newest``, clipped
    below at the episode's ``first`` frame. ``xp`` is ``numpy`` or ``jax.numpy``."""
    offsets = xp.arange(stack - 1, -1, -1)
    return xp.maximum(newest[:, None] - offsets[None, :], first[:, None])


def gather_stacks(frames: Any, newest: Any, first: Any, stack: int, xp: Any = np) -> Any:
    """The stacks whose newest frames are ``newest``: (len(newest), C * stack, H, W), with
    NumPy or inside compiled code (``xp=jax.numpy``)."""
    _, c, h, w = frames.shape
    return frames[stack_indices(newest, first, stack, xp)].reshape(-1, c * stack, h, w)


@dataclass(frozen=True)
class PixelDataset(Episodes):
    """Transitions whose observations are stacks of frames, each frame stored once."""

    frames: np.ndarray
    """(F, C, H, W) uint8, every episode's frames back to back."""
    actions: np.ndarray
    """(N, A) float32: the action taken in transition t."""
    rewards: np.ndarray
    terminals: np.ndarray
    timeouts: np.ndarray
    frame_index: np.ndarray
    """(N,) int32: the newest frame of transition t's observation; the next one's is + 1."""
    first_frame: np.ndarray
    """(N,) int32: the first frame of transition t's episode."""
    episode_starts: np.ndarray
    """Index of each episode's first transition."""
    info: DatasetInfo
    stack: int = FRAME_STACK

    def __post_init__(self) -> None:
        n = len(self.rewards)
        if self.frames.dtype != np.uint8 or self.frames.ndim != 4:
            raise VacoError(f"{self.info.name}: frames must be (F, C, H, W) uint8")
        for key in ("actions", "terminals", "timeouts", "frame_index", "first_frame"):
            if len(getattr(self, key)) != n:
                raise VacoError(
                    f"{self.info.name}: '{key}' has {len(getattr(self, key))} rows, rewards has {n}"
                )
        if n and (self.frame_index.max() + 1 >= len(self.frames) or self.frame_index.min() < 0):
            raise VacoError(f"{self.info.name}: a transition points past the last frame")
        if not np.all(np.isfinite(self.actions)) or not np.all(np.isfinite(self.rewards)):
            raise VacoError(f"{self.info.name}: actions or rewards hold NaN or inf")

    @property
    def frame_shape(self) -> tuple[int, int, int]:
        c, h, w = self.frames.shape[1:]
        return int(c), int(h), int(w)

    @property
    def obs_dim(self) -> int:
        """One observation's size flattened (as evaluation passes it around)."""
        return int(np.prod(self.obs_shape))

    @property
    def obs_shape(self) -> tuple[int, int, int]:
        """One observation: ``stack`` frames along the channel axis."""
        c, h, w = self.frame_shape
        return c * self.stack, h, w

    def observations(self, rows: np.ndarray) -> np.ndarray:
        """The stacked observations of ``rows``, (len(rows), C * stack, H, W) uint8 (a copy:
        for checks and evaluation, never the training batch)."""
        return gather_stacks(
            self.frames, self.frame_index[rows], self.first_frame[rows], self.stack
        )

    def next_observations(self, rows: np.ndarray) -> np.ndarray:
        newest = self.frame_index[rows] + 1
        return gather_stacks(self.frames, newest, self.first_frame[rows], self.stack)

    def summary(self) -> dict[str, Any]:
        """The facts `vaco data info` prints."""
        shape = {
            "obs_shape": "x".join(str(d) for d in self.obs_shape),
            "frame_stack": self.stack,
            "frames": len(self.frames),
            "frames_bytes": int(self.frames.nbytes),
        }
        return self.summarize(shape)


def from_episodes(
    episodes: Sequence[EpisodeRows],
    info: DatasetInfo,
    stack: int = FRAME_STACK,
    frames: np.ndarray | None = None,
) -> PixelDataset:
    """Transitions from episodes in V-D4RL's row convention (see the module docstring).

    ``frames``, when given, already holds the episodes' frames back to back (a reader that
    filled it in place, so the frames are never copied); otherwise they are concatenated."""
    if not episodes:
        raise VacoError(f"{info.name}: no episodes")
    shape = episodes[0].frames.shape[1:]
    for ep in episodes:
        if ep.frames.shape[1:] != shape:
            raise VacoError(
                f"{ep.source}: frames are {ep.frames.shape[1:]}, the first "
                f"episode's are {shape}; one dataset has one image size"
            )
        if len(ep.frames) < 2:
            raise VacoError(f"{ep.source}: an episode of {len(ep.frames)} row has no transition")
        inner = ep.discounts[1:-1]
        if np.any(inner == 0):
            row = int(np.flatnonzero(inner == 0)[0]) + 1
            raise VacoError(
                f"{ep.source}: discount 0 at row {row}, before the episode's last "
                "row; a terminal row must end its episode"
            )
    lengths = np.array([len(ep.frames) for ep in episodes])
    frame_starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    if frames is None:
        frames = np.concatenate([ep.frames for ep in episodes])
    actions = np.concatenate([ep.actions[1:] for ep in episodes]).astype(np.float32)
    rewards = np.concatenate([ep.rewards[1:] for ep in episodes]).astype(np.float32)
    terminals = np.concatenate([ep.discounts[1:] == 0 for ep in episodes]).astype(np.float32)
    timeouts = np.zeros_like(terminals)
    ends = np.cumsum(lengths - 1) - 1
    timeouts[ends] = 1.0 - terminals[ends]
    frame_index = np.concatenate(
        [start + np.arange(n - 1) for start, n in zip(frame_starts, lengths, strict=True)]
    ).astype(np.int32)
    first_frame = np.repeat(frame_starts, lengths - 1).astype(np.int32)
    return PixelDataset(
        frames=frames,
        actions=actions,
        rewards=rewards,
        terminals=terminals,
        timeouts=timeouts,
        frame_index=frame_index,
        first_frame=first_frame,
        episode_starts=np.concatenate([[0], np.cumsum(lengths - 1)[:-1]]).astype(np.int64),
        info=info,
        stack=stack,
    )
