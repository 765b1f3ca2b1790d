"""What every algorithm shares: the common config fields, optimisers, target updates, and the
`Algorithm` shape the training loop drives.

An algorithm is a config plus pure update functions ``(state, batch, key) -> (state,
metrics)``, grouped into `Phase`s (VACO's Algorithm 1 has a value phase, then a bi-level
phase). It never logs, evaluates or checkpoints; `vaco.train` does that.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax

from vaco.data.sampling import Batch

State = dict[str, Any]
Metrics = dict[str, jax.Array]
UpdateFn = Callable[[State, Batch, jax.Array], tuple[State, Metrics]]


def doc(text: str, default: Any) -> Any:
    """A dataclass field with a help text (shown by ``vaco train --algo X --list-options``)."""
    return field(default=default, metadata={"help": text})


@dataclass(frozen=True)
class CommonConfig:
    """Fields every algorithm has; defaults are the paper's Table 7."""

    batch_size: int = doc("minibatch size", 256)
    hidden: int = doc("hidden units per layer", 256)
    n_layers: int = doc("linear layers per network (3: two hidden layers and the output)", 3)
    discount: float = doc("discount factor gamma", 0.99)
    lr: float = doc("learning rate of value, critic and policy networks", 3e-4)
    adam_eps: float = doc("Adam epsilon", 1e-5)
    weight_decay: float = doc("L2 weight decay added to gradients (PyTorch Adam semantics)", 1e-6)
    tau: float = doc("Polyak rate of target networks", 0.005)
    normalize_states: bool = doc("standardise states with dataset mean/std (TD3+BC)", False)
    reward_mode: str = doc(
        "reward convention: auto, none, locomotion (IQL) or antmaze (r - 1)", "auto"
    )


def config_fields(config_cls: type) -> list[tuple[str, str, Any, str]]:
    """(name, type, default, help) of every field, for help texts and override parsing."""
    return [
        (f.name, str(f.type), f.default, f.metadata.get("help", ""))
        for f in dataclasses.fields(config_cls)
    ]


class Net(NamedTuple):
    params: Any
    opt_state: Any


class Phase(NamedTuple):
    name: str
    steps: int
    update: UpdateFn


def make_optimizer(lr: float, eps: float, weight_decay: float) -> optax.GradientTransformation:
    return optax.chain(optax.add_decayed_weights(weight_decay), optax.adam(lr, eps=eps))


def init_net(opt: optax.GradientTransformation, params: Any) -> Net:
    return Net(params, opt.init(params))


def apply_grads(opt: optax.GradientTransformation, net: Net, grads: Any) -> Net:
    updates, opt_state = opt.update(grads, net.opt_state, net.params)
    return Net(optax.apply_updates(net.params, updates), opt_state)


def polyak(target: Any, online: Any, tau: float) -> Any:
    return jax.tree_util.tree_map(lambda t, o: (1.0 - tau) * t + tau * o, target, online)


def copy_params(params: Any) -> Any:
    """A distinct copy, so target networks never alias online buffers (buffer donation)."""
    return jax.tree_util.tree_map(jnp.array, params)


def tree_rms(tree: Any) -> jax.Array:
    leaves = jax.tree_util.tree_leaves(tree)
    total = sum(jnp.sum(x**2) for x in leaves)
    count = sum(x.size for x in leaves)
    return jnp.sqrt(total / count)
