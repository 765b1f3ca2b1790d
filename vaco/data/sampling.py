"""Minibatch sampling inside compiled code, with explicit keys.

`Batch` names a transition's fields as the dataset, D4RL and Minari do (``observations``,
``actions``, ``rewards``, ``next_observations``, ``terminals``); offline sampling, SAC's
replay buffer and recording all use these names. The whole dataset lives on the device as a
`Batch` of arrays; `sample_batch` draws indices
uniformly with replacement from a key, so it can run inside `lax.scan` and under `vmap`.
A pixel dataset lives on the device as `PixelArrays` (each frame once); `sample_pixel_batch`
gathers its frame stacks by index into the same `Batch`.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from vaco.data.dataset import Dataset
from vaco.data.pixels import PixelDataset, gather_stacks


class Batch(NamedTuple):
    observations: jax.Array
    actions: jax.Array
    rewards: jax.Array
    next_observations: jax.Array
    terminals: jax.Array
    """1.0 where the transition is a true termination (no bootstrapping), else 0.0; a
    timeout is not one."""


def device_arrays(dataset: Dataset) -> Batch:
    """The dataset's transitions as device arrays (timeouts are not terminals)."""
    return Batch(
        observations=jnp.asarray(dataset.observations),
        actions=jnp.asarray(dataset.actions),
        rewards=jnp.asarray(dataset.rewards),
        next_observations=jnp.asarray(dataset.next_observations),
        terminals=jnp.asarray(dataset.terminals),
    )


def sample_batch(data: Batch, key: jax.Array, batch_size: int) -> Batch:
    n = data.rewards.shape[0]
    idx = jax.random.randint(key, (batch_size,), 0, n)
    return Batch(*(x[idx] for x in data))


class PixelArrays(NamedTuple):
    """A `PixelDataset` on the device: its frames once, and each transition's frame indices.
    `sample_pixel_batch` builds the stacks of a minibatch from them by index."""

    frames: jax.Array
    """(F, C, H, W) uint8."""
    actions: jax.Array
    rewards: jax.Array
    terminals: jax.Array
    frame_index: jax.Array
    first_frame: jax.Array


def pixel_device_arrays(dataset: PixelDataset) -> PixelArrays:
    """The dataset on the device, frames as uint8 (a 100k-transition 84px dataset is ~2.1 GB).
    ``device_put`` moves the frames with one copy (``jnp.asarray`` makes a second, transient
    one: 3x the frames at its peak, measured on CPU)."""
    return PixelArrays(
        frames=jax.device_put(dataset.frames),
        actions=jnp.asarray(dataset.actions),
        rewards=jnp.asarray(dataset.rewards),
        terminals=jnp.asarray(dataset.terminals),
        frame_index=jnp.asarray(dataset.frame_index),
        first_frame=jnp.asarray(dataset.first_frame),
    )


def sample_pixel_batch(data: PixelArrays, key: jax.Array, batch_size: int, stack: int) -> Batch:
    """A minibatch whose observations are (B, C * stack, H, W) uint8 stacks gathered from the
    frames by index (the next observation's newest frame is the next one), inside compiled
    code: no stacked copy of the dataset exists anywhere."""
    n = data.rewards.shape[0]
    idx = jax.random.randint(key, (batch_size,), 0, n)
    newest, first = data.frame_index[idx], data.first_frame[idx]
    return Batch(
        observations=gather_stacks(data.frames, newest, first, stack, jnp),
        actions=data.actions[idx],
        rewards=data.rewards[idx],
        next_observations=gather_stacks(data.frames, newest + 1, first, stack, jnp),
        terminals=data.terminals[idx],
    )


Sampler = Callable[[Any, jax.Array, int], Batch]
"""``(device data, key, batch_size) -> Batch``: `sample_batch`, or `sample_pixel_batch` with
the dataset's stack."""


def device_data(dataset: Dataset | PixelDataset) -> Batch | PixelArrays:
    """A dataset on the device, in the layout its sampler reads (`sampler_for`)."""
    if isinstance(dataset, PixelDataset):
        return pixel_device_arrays(dataset)
    return device_arrays(dataset)


def sampler_for(dataset: Dataset | PixelDataset) -> Sampler:
    """The compiled-code sampler of ``dataset``'s device layout."""
    if isinstance(dataset, PixelDataset):
        return partial(sample_pixel_batch, stack=dataset.stack)
    return sample_batch
