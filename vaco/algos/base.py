"""What every algorithm shares: the `Algorithm` contract the training loop drives, the common
config fields, optimisers and target updates.

An algorithm is a typed config, a typed state (a NamedTuple pytree) and pure update
functions ``(state, batch, key) -> (state, metrics)``, grouped into `Phase`s (VACO's
Algorithm 1 has a value phase, then a bi-level phase). It never logs, evaluates or
checkpoints; `vaco.loop.train` does that.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, NamedTuple, Protocol, TypeVar

import jax
import jax.numpy as jnp
import optax

from vaco.algos.configs import CommonConfig
from vaco.data.sampling import Batch

S = TypeVar("S")
Metrics = dict[str, jax.Array]
UpdateFn = Callable[[S, Batch, jax.Array], tuple[S, Metrics]]


class Net(NamedTuple):
    """A network's parameters and its optimiser state (flax's TrainState, minus the apply)."""

    params: Any
    opt_state: Any


class Phase(NamedTuple, Generic[S]):
    name: str
    steps: int
    update: UpdateFn[S]
    evaluates: bool = True
    """Whether the loop evaluates the policy in this phase (VACO's value phase does not)."""


class Algorithm(Protocol[S]):
    """What the training loop needs of an algorithm."""

    config: CommonConfig

    def init(self, key: jax.Array) -> S:
        """A fresh state from one key."""
        ...

    def phases(self, steps: int) -> list[Phase[S]]:
        """The phases of a run of ``steps`` updates per phase, in order."""
        ...

    def act(self, state: S, obs: jax.Array) -> jax.Array:
        """The deterministic policy's actions in [-1, 1] for (normalised) observations."""
        ...


def make_optimizer(lr: float, eps: float, weight_decay: float) -> optax.GradientTransformation:
    return optax.chain(optax.add_decayed_weights(weight_decay), optax.adam(lr, eps=eps))


def init_net(opt: optax.GradientTransformation, params: Any) -> Net:
    return Net(params, opt.init(params))


def apply_grads(
    opt: optax.GradientTransformation, net: Net, grads: Any, scale: jax.Array | None = None
) -> Net:
    """One optimiser step; ``scale`` multiplies the step (a learning-rate schedule's share)."""
    updates, opt_state = opt.update(grads, net.opt_state, net.params)
    if scale is not None:
        updates = jax.tree_util.tree_map(lambda u: scale * u, updates)
    return Net(optax.apply_updates(net.params, updates), opt_state)


def polyak(target: Any, online: Any, tau: float) -> Any:
    """``tau * online + (1 - tau) * target``."""
    return optax.incremental_update(online, target, tau)


def copy_params(params: Any) -> Any:
    """A distinct copy, so target networks never alias online buffers (buffer donation)."""
    return jax.tree_util.tree_map(jnp.array, params)


def standardize(x: jax.Array, eps: float = 1e-6) -> jax.Array:
    """``(x - mean) / (std + eps)`` over the batch."""
    return (x - jnp.mean(x)) / (jnp.std(x) + eps)


def tree_rms(tree: Any) -> jax.Array:
    leaves = jax.tree_util.tree_leaves(tree)
    total = sum(jnp.sum(x**2) for x in leaves)
    count = sum(x.size for x in leaves)
    return jnp.sqrt(total / count)
