"""What every algorithm shares: the `Algorithm` contract the training loop drives, the common
config fields, optimisers and target updates.

An algorithm is a typed config, a typed state (a NamedTuple pytree) and pure update
functions ``(state, batch, key) -> (state, metrics)``, grouped into `Phase`s (VACO's
Algorithm 1 has a value phase, then a bi-level phase). It never logs, evaluates or
checkpoints; `vaco.train` does that.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Generic, Literal, NamedTuple, Protocol, TypeVar

import jax
import jax.numpy as jnp
import optax

from vaco.data.preprocess import RewardMode
from vaco.data.sampling import Batch
from vaco.errors import VacoError

S = TypeVar("S")
Metrics = dict[str, jax.Array]
UpdateFn = Callable[[S, Batch, jax.Array], tuple[S, Metrics]]


def doc(text: str, default: Any) -> Any:
    """A dataclass field with a help text (shown by ``vaco train --algo X --list-options``)."""
    return field(default=default, metadata={"help": text})


def literal_choices(hint: Any) -> tuple[Any, ...] | None:
    """The allowed values of a ``Literal[...]`` type hint, else None."""
    return typing.get_args(hint) if typing.get_origin(hint) is Literal else None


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
    reward_mode: RewardMode = doc(
        "reward convention: auto, none, locomotion (IQL) or antmaze (r - 1)", "auto"
    )
    pixel_features: int = doc("pixels only: features of the encoder's output (DrQ's 50)", 50)
    pixel_filters: int = doc("pixels only: filters of each 3x3 convolution (DrQ's 32)", 32)
    pixel_shift: int = doc("pixels only: random-shift augmentation, in pixels (DrQ's 4)", 4)

    def __post_init__(self) -> None:
        """Refuse values outside a field's ``Literal`` choices, and sizes below 1."""
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            choices = literal_choices(hints[f.name])
            if choices is not None and value not in choices:
                raise VacoError(f"unknown {f.name} '{value}'; use {', '.join(map(str, choices))}")
        for name in ("batch_size", "hidden", "n_layers", "pixel_features", "pixel_filters"):
            if getattr(self, name) < 1:
                raise VacoError(f"{name} must be at least 1 (got {getattr(self, name)})")


def config_fields(config_cls: type) -> list[tuple[str, Any, Any, str]]:
    """(name, type hint, default, help) of every field, for help texts and override parsing."""
    hints = typing.get_type_hints(config_cls)
    return [
        (f.name, hints[f.name], f.default, f.metadata.get("help", ""))
        for f in dataclasses.fields(config_cls)
    ]


def type_name(hint: Any) -> str:
    choices = literal_choices(hint)
    return " | ".join(map(str, choices)) if choices else getattr(hint, "__name__", str(hint))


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


def apply_grads(opt: optax.GradientTransformation, net: Net, grads: Any) -> Net:
    updates, opt_state = opt.update(grads, net.opt_state, net.params)
    return Net(optax.apply_updates(net.params, updates), opt_state)


def polyak(target: Any, online: Any, tau: float) -> Any:
    """``tau * online + (1 - tau) * target``."""
    return optax.incremental_update(online, target, tau)


def copy_params(params: Any) -> Any:
    """A distinct copy, so target networks never alias online buffers (buffer donation)."""
    return jax.tree_util.tree_map(jnp.array, params)


def tree_rms(tree: Any) -> jax.Array:
    leaves = jax.tree_util.tree_leaves(tree)
    total = sum(jnp.sum(x**2) for x in leaves)
    count = sum(x.size for x in leaves)
    return jnp.sqrt(total / count)
