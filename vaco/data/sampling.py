"""Minibatch sampling inside compiled code, with explicit keys.

The whole dataset lives on the device as a `Batch` of arrays; `sample_batch` draws indices
uniformly with replacement from a key, so it can run inside `lax.scan` and under `vmap`.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from vaco.data.dataset import Dataset


class Batch(NamedTuple):
    observations: jax.Array
    actions: jax.Array
    rewards: jax.Array
    next_observations: jax.Array
    dones: jax.Array
    """1.0 where the transition is a true termination (no bootstrapping), else 0.0."""


def device_arrays(dataset: Dataset) -> Batch:
    """The dataset's transitions as device arrays (timeouts are not dones)."""
    return Batch(
        observations=jnp.asarray(dataset.observations),
        actions=jnp.asarray(dataset.actions),
        rewards=jnp.asarray(dataset.rewards),
        next_observations=jnp.asarray(dataset.next_observations),
        dones=jnp.asarray(dataset.terminals),
    )


def sample_batch(data: Batch, key: jax.Array, batch_size: int) -> Batch:
    n = data.rewards.shape[0]
    idx = jax.random.randint(key, (batch_size,), 0, n)
    return Batch(*(x[idx] for x in data))
