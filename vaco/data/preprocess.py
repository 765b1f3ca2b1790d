"""Preprocessing computed from a dataset and stored with every run, so that evaluation
applies exactly what training saw.

- State normalisation (TD3+BC): ``(s - mean) / std`` with per-dimension statistics of the
  dataset's observations (``std + 1e-3`` as in TD3+BC, so constant dimensions stay finite).
- Reward conventions: ``locomotion`` is IQL's ``r * 1000 / (max_return - min_return)`` over
  episode returns; ``antmaze`` is IQL's ``r - 1``; ``none`` leaves rewards alone. ``auto``
  picks ``antmaze`` for AntMaze, ``locomotion`` for the MuJoCo locomotion families
  (hopper, halfcheetah, walker2d, ant; matched on whole name parts, so ``Hopper-v5`` is
  scaled too, unlike CORL's lower-case match) and ``none`` otherwise.
"""

from __future__ import annotations

import typing
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from vaco.config import RewardMode
from vaco.data.dataset import Dataset
from vaco.data.pixels import PixelDataset
from vaco.data.scores import env_family
from vaco.errors import VacoError

"""The reward conventions a config's ``reward_mode`` may name."""
LOCOMOTION_FAMILIES = ("hopper", "halfcheetah", "walker2d", "ant")
STD_EPS = 1e-3


@dataclass(frozen=True)
class Preprocessing:
    obs_mean: list[float]
    obs_std: list[float]
    reward_mode: str
    reward_scale: float
    reward_shift: float
    action_low: list[float]
    action_high: list[float]
    obs_keys: list[str] | None = None
    """The order dict observations were flattened in (`vaco.data.domains`); evaluation
    flattens the environment's observations the same way. None: array observations."""

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        if not self.obs_mean:  # pixels: frames stay uint8, the encoder scales them
            return np.asarray(obs)
        mean = np.asarray(self.obs_mean, np.float32)
        std = np.asarray(self.obs_std, np.float32)
        return ((np.asarray(obs, np.float32) - mean) / std).astype(np.float32)

    def transform_rewards(self, rewards: np.ndarray) -> np.ndarray:
        return (rewards * self.reward_scale + self.reward_shift).astype(np.float32)

    def unit_actions(self, actions: np.ndarray) -> np.ndarray:
        """Environment actions -> the policy's [-1, 1] box."""
        low, high = (
            np.asarray(self.action_low, np.float32),
            np.asarray(self.action_high, np.float32),
        )
        return np.clip(2.0 * (actions - low) / (high - low) - 1.0, -1.0, 1.0).astype(np.float32)

    def env_actions(self, unit: np.ndarray) -> np.ndarray:
        """The policy's [-1, 1] actions -> environment actions."""
        low, high = (
            np.asarray(self.action_low, np.float32),
            np.asarray(self.action_high, np.float32),
        )
        return (low + (np.asarray(unit, np.float32) + 1.0) * 0.5 * (high - low)).astype(np.float32)

    def apply(self, dataset: Any) -> Any:
        """``dataset`` (a `Dataset` or a `PixelDataset`) as the algorithms see it."""
        if isinstance(dataset, PixelDataset):
            return dataset.replace(
                actions=self.unit_actions(dataset.actions),
                rewards=self.transform_rewards(dataset.rewards),
            )
        return dataset.replace(
            observations=self.normalize_obs(dataset.observations),
            next_observations=self.normalize_obs(dataset.next_observations),
            actions=self.unit_actions(dataset.actions),
            rewards=self.transform_rewards(dataset.rewards),
        )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Preprocessing:
        return cls(**data)


def resolve_reward_mode(mode: str, dataset: Dataset | PixelDataset) -> str:
    if mode not in typing.get_args(RewardMode):
        raise VacoError(
            f"unknown reward mode '{mode}'; use {', '.join(typing.get_args(RewardMode))}"
        )
    if mode != "auto":
        return mode
    if isinstance(dataset, PixelDataset):  # DeepMind Control from pixels: raw rewards (DrQ+BC)
        return "none"
    family = None
    for name in (dataset.info.env_id, dataset.info.name):
        family = family or env_family(name)
    if family == "antmaze":
        return "antmaze"
    if family in LOCOMOTION_FAMILIES:
        return "locomotion"
    return "none"


def fit_preprocessing(
    dataset: Dataset | PixelDataset,
    normalize_states: bool,
    reward_mode: str,
    action_bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> Preprocessing:
    """Statistics for ``dataset`` under the chosen conventions.

    Actions are mapped to the policy's [-1, 1] box with ``action_bounds`` (the environment's
    action space); without them, data already inside [-1, 1] is left alone and other data is
    scaled by its per-dimension min and max.
    """
    if action_bounds is not None:
        low, high = (np.asarray(b, np.float64).reshape(-1) for b in action_bounds)
    elif np.all(np.abs(dataset.actions) <= 1.0):
        low, high = -np.ones(dataset.act_dim), np.ones(dataset.act_dim)
    else:
        low, high = dataset.actions.min(axis=0), dataset.actions.max(axis=0)
        high = np.where(high > low, high, low + 1.0)
    if isinstance(dataset, PixelDataset):  # frames are not standardised (DrQ scales them)
        mean = std = np.zeros(0, np.float32)
    elif normalize_states:
        mean = dataset.observations.mean(axis=0)
        std = dataset.observations.std(axis=0) + STD_EPS
    else:
        mean = np.zeros(dataset.obs_dim, np.float32)
        std = np.ones(dataset.obs_dim, np.float32)
    mode = resolve_reward_mode(reward_mode, dataset)
    keys = dataset.info.extra.get("obs_keys")
    scale, shift = 1.0, 0.0
    if mode == "locomotion":
        returns = dataset.episode_returns
        spread = float(returns.max() - returns.min())
        if spread <= 0:
            raise VacoError(
                f"{dataset.info.name}: all episode returns are equal, so locomotion reward "
                "scaling is undefined; use --reward-mode none"
            )
        scale = 1000.0 / spread
    elif mode == "antmaze":
        shift = -1.0
    return Preprocessing(
        obs_mean=[float(x) for x in mean],
        obs_std=[float(x) for x in std],
        reward_mode=mode,
        reward_scale=scale,
        reward_shift=shift,
        action_low=[float(x) for x in low],
        action_high=[float(x) for x in high],
        obs_keys=None if keys is None else list(keys),
    )
