"""Minibatch sampling inside compiled code, with explicit keys.

`Batch` names a transition's fields as the dataset, D4RL and Minari do (``observations``,
``actions``, ``rewards``, ``next_observations``, ``terminals``); offline sampling, SAC's
replay buffer and recording all use these names. The whole dataset lives on the device as a
`Batch` of arrays; `sample_batch` draws indices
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
