"""Networks (Table 7): 3-layer MLPs (two hidden layers of 256 ReLU units and a linear output).

Flax's linen modules are used for their pure ``init`` / ``apply`` split: parameters are plain
nested dicts, which keeps updates pure, makes ``vmap`` over seeds trivial and lets checkpoints
be flat arrays.
"""

from __future__ import annotations

from collections.abc import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp


class MLP(nn.Module):
    """ReLU hidden layers, then a linear output; with ``dropout`` > 0, dropout after every
    hidden layer unless ``deterministic`` (it has no parameters, so the parameter tree is
    the same either way)."""

    hidden: Sequence[int]
    out: int
    dropout: float = 0.0
    zero_output: bool = False
    """Start the output layer at zero (so the network's output starts at 0 for every input)."""

    @nn.compact
    def __call__(self, x: jax.Array, deterministic: bool = True) -> jax.Array:
        for width in self.hidden:
            x = nn.relu(nn.Dense(width)(x))
            if self.dropout > 0.0:
                x = nn.Dropout(self.dropout, deterministic=deterministic)(x)
        if self.zero_output:
            return nn.Dense(self.out, kernel_init=nn.initializers.zeros)(x)
        return nn.Dense(self.out)(x)


class Policy(nn.Module):
    """Deterministic policy, tanh-squashed into the [-1, 1] action box. ``dropout`` acts in
    training only (``deterministic=False``, with a ``dropout`` rng); actions never use it."""

    hidden: Sequence[int]
    act_dim: int
    dropout: float = 0.0

    @nn.compact
    def __call__(self, obs: jax.Array, deterministic: bool = True) -> jax.Array:
        return jnp.tanh(MLP(self.hidden, self.act_dim, self.dropout)(obs, deterministic))


class TwinQ(nn.Module):
    """Two independent Q-networks on ``concat(s, a)``; returns ``(q1, q2)``, each (B,)."""

    hidden: Sequence[int]

    @nn.compact
    def __call__(self, obs: jax.Array, act: jax.Array) -> tuple[jax.Array, jax.Array]:
        x = jnp.concatenate([obs, act], axis=-1)
        q1 = MLP(self.hidden, 1, name="q1")(x)[..., 0]
        q2 = MLP(self.hidden, 1, name="q2")(x)[..., 0]
        return q1, q2


class ValueNet(nn.Module):
    hidden: Sequence[int]

    @nn.compact
    def __call__(self, obs: jax.Array) -> jax.Array:
        return MLP(self.hidden, 1)(obs)[..., 0]


class MetaScorer(nn.Module):
    """The meta-scoring network ``w_alpha(s, a, Q)``: an MLP with a positive output.

    ``output="softplus"``: ``softplus(f)``, unbounded above. ``output="bounded"``:
    ``ratio ** (tanh(f) / 2)``, so any two weights differ by at most the factor ``ratio``
    (which bounds how far weighted BC can move from BC; see `VACOConfig.meta_output`).
    Which inputs it sees (state, action, Q) is decided by the caller, which concatenates them.
    ``center``: the logits' mean over the batch (the first axis) is subtracted first, so a
    shift common to the batch, which changes no normalised weight, cannot drift the logits
    into the bound's flat ends. ``center_by="median"`` subtracts their batch median instead,
    so the bound's window is the batch median's weight times ``ratio ** -0.5`` to
    ``ratio ** 0.5``, the window `state_advantage_weights` clips its exponent to.
    ``zero_init``: the output layer starts at zero, so every logit starts at 0 (a uniform
    factor, for a network that learns a correction to prior weights).
    """

    hidden: Sequence[int]
    output: str = "softplus"
    ratio: float = 20.0
    center: bool = False
    center_by: str = "mean"
    zero_init: bool = False

    @nn.compact
    def __call__(self, x: jax.Array) -> jax.Array:
        logits = MLP(self.hidden, 1, zero_output=self.zero_init)(x)[..., 0]
        if self.center:
            middle = jnp.median if self.center_by == "median" else jnp.mean
            logits = logits - middle(logits, axis=0, keepdims=True)
        if self.output == "bounded":
            return jnp.exp(0.5 * jnp.log(self.ratio) * jnp.tanh(logits))
        return nn.softplus(logits)


LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0


class GaussianPolicy(nn.Module):
    """tanh-squashed Gaussian; one MLP whose outputs are ``(mean, log_std)``. Its first
    ``act_dim`` outputs are the mean, so the deterministic policy is ``tanh(mean)``."""

    hidden: tuple[int, ...]
    act_dim: int

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        out = MLP(self.hidden, 2 * self.act_dim)(obs)
        mean, log_std = out[..., : self.act_dim], out[..., self.act_dim :]
        return mean, jnp.clip(log_std, LOG_STD_MIN, LOG_STD_MAX)


def sample_action(
    mean: jax.Array, log_std: jax.Array, key: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """A squashed sample and its log-probability (with the tanh correction)."""
    std = jnp.exp(log_std)
    u = mean + std * jax.random.normal(key, mean.shape)
    logp = jnp.sum(-0.5 * ((u - mean) / std) ** 2 - log_std - 0.5 * jnp.log(2 * jnp.pi), axis=-1)
    a = jnp.tanh(u)
    logp -= jnp.sum(jnp.log(1.0 - a**2 + 1e-6), axis=-1)
    return a, logp


def hidden_sizes(width: int, n_layers: int) -> tuple[int, ...]:
    """Hidden widths of an MLP with ``n_layers`` linear layers in all."""
    return (width,) * (n_layers - 1)
