"""Any of vaco's algorithms on pixels: DrQ's convolutional encoder in front of it.

`PixelAlgorithm` wraps a state-vector algorithm. Each update:

1. shifts the batch's frame stacks at random (DrQ's augmentation: pad ``pixel_shift`` pixels
   by repeating the edge, crop back at a random offset, per sample);
2. encodes them, ``(B, 3k, H, W) uint8 -> (B, pixel_features)``: four 3x3 convolutions of
   ``pixel_filters`` filters, the first with stride 2, then a linear layer, LayerNorm and
   tanh (DrQ-v2's encoder and trunk);
3. trains the encoder through the algorithm's `representation_loss` on those features (its
   critic's loss, as DrQ+BC trains its encoder; BC, which has no critic, its BC loss);
4. runs the algorithm's own update on the features with gradients stopped, so the policy
   and VACO's meta network read them without moving the encoder.

In a phase where the algorithm keeps its critic fixed (VACO's bi-level phase,
``frozen_representation_phases``) the encoder stays fixed too, since it is part of that
critic. Observations are frames as stored (uint8); the encoder scales them to [-0.5, 0.5].
"""

from __future__ import annotations

from typing import Any, NamedTuple

import flax.linen as nn
import jax
import jax.numpy as jnp

from vaco.algos.base import Metrics, Net, Phase, apply_grads, init_net, make_optimizer
from vaco.algos.configs import CommonConfig
from vaco.data.sampling import Batch
from vaco.errors import VacoError


class PixelEncoder(nn.Module):
    """DrQ's encoder: frame stacks (B, C, H, W), channels first, to (B, features)."""

    filters: int = 32
    features: int = 50

    @nn.compact
    def __call__(self, obs: jax.Array) -> jax.Array:
        x = jnp.transpose(obs.astype(jnp.float32) / 255.0 - 0.5, (0, 2, 3, 1))
        x = nn.relu(nn.Conv(self.filters, (3, 3), strides=2, padding="VALID")(x))
        for _ in range(3):
            x = nn.relu(nn.Conv(self.filters, (3, 3), strides=1, padding="VALID")(x))
        x = nn.Dense(self.features)(x.reshape(x.shape[0], -1))
        return jnp.tanh(nn.LayerNorm()(x))


def random_shift(obs: jax.Array, key: jax.Array, pad: int) -> jax.Array:
    """DrQ's augmentation: each sample padded by ``pad`` (edge values repeated) and cropped
    back to its size at an offset drawn uniformly from [0, 2 * pad] on each axis."""
    if pad == 0:
        return obs
    b, c, h, w = obs.shape
    padded = jnp.pad(obs, ((0, 0), (0, 0), (pad, pad), (pad, pad)), mode="edge")
    offsets = jax.random.randint(key, (b, 2), 0, 2 * pad + 1)

    def crop(image: jax.Array, offset: jax.Array) -> jax.Array:
        return jax.lax.dynamic_slice(image, (0, offset[0], offset[1]), (c, h, w))

    return jax.vmap(crop)(padded, offsets)


MIN_IMAGE = 15
"""The smallest image side the encoder accepts: its three stride-1 convolutions need 7
pixels from the stride-2 one, which needs 15."""


class PixelState(NamedTuple):
    encoder: Net
    inner: Any
    """The wrapped algorithm's state, whose networks read encoded features."""


class PixelAlgorithm:
    """``algo_cls`` (BC, TD3+BC, IQL, VACO, ...) reading frame stacks through an encoder."""

    def __init__(
        self, algo_cls: type, config: CommonConfig, obs_shape: tuple[int, ...], act_dim: int
    ) -> None:
        if not hasattr(algo_cls, "representation_loss"):
            raise VacoError(
                f"{getattr(algo_cls, 'name', algo_cls.__name__)} does not train on pixels; "
                "use bc, td3bc, iql or vaco"
            )
        if len(obs_shape) != 3 or min(obs_shape[1:]) < MIN_IMAGE:
            raise VacoError(
                f"pixel observations must be (C, H, W) with H, W >= {MIN_IMAGE} (got {obs_shape})"
            )
        self.config, self.obs_shape, self.act_dim = config, tuple(obs_shape), act_dim
        self.encoder = PixelEncoder(config.pixel_filters, config.pixel_features)
        self.encoder_opt = make_optimizer(config.lr, config.adam_eps, config.weight_decay)
        self.inner = algo_cls(config, config.pixel_features, act_dim)
        self.name = f"{self.inner.name}-pixels"
        self.frozen = tuple(getattr(self.inner, "frozen_representation_phases", ()))

    def init(self, key: jax.Array) -> PixelState:
        ke, ki = jax.random.split(key)
        params = self.encoder.init(ke, jnp.zeros((1, *self.obs_shape), jnp.uint8))
        return PixelState(init_net(self.encoder_opt, params), self.inner.init(ki))

    def encode(self, params: Any, obs: jax.Array) -> jax.Array:
        """Features of observations shaped as stored, or flattened (evaluation's vectors)."""
        lead = obs.shape[: obs.ndim - 3] if obs.shape[-3:] == self.obs_shape else obs.shape[:-1]
        flat = obs.reshape(-1, *self.obs_shape)
        return self.encoder.apply(params, flat).reshape(*lead, -1)

    def wrap(self, phase: Phase[Any]) -> Phase[PixelState]:
        train_encoder = phase.name not in self.frozen

        def update(state: PixelState, batch: Batch, key: jax.Array) -> tuple[PixelState, Metrics]:
            k_aug1, k_aug2, k_inner = jax.random.split(key, 3)
            pad = self.config.pixel_shift
            obs = random_shift(batch.observations, k_aug1, pad)
            nxt = random_shift(batch.next_observations, k_aug2, pad)

            def features(params: Any) -> Batch:
                return batch._replace(
                    observations=self.encoder.apply(params, obs),
                    next_observations=jax.lax.stop_gradient(self.encoder.apply(params, nxt)),
                )

            metrics: Metrics = {}
            encoder = state.encoder
            if train_encoder:

                def loss(params: Any) -> tuple[jax.Array, Batch]:
                    feats = features(params)
                    return self.inner.representation_loss(state.inner, feats), feats

                (value, feats), grads = jax.value_and_grad(loss, has_aux=True)(encoder.params)
                encoder = apply_grads(self.encoder_opt, encoder, grads)
                metrics["encoder_loss"] = value
            else:
                feats = features(encoder.params)
            inner, inner_metrics = phase.update(state.inner, jax.lax.stop_gradient(feats), k_inner)
            return PixelState(encoder, inner), {**inner_metrics, **metrics}

        return Phase(phase.name, phase.steps, update, phase.evaluates)

    def phases(self, steps: int) -> list[Phase[PixelState]]:
        return [self.wrap(p) for p in self.inner.phases(steps)]

    def act(self, state: PixelState, obs: jax.Array) -> jax.Array:
        return self.inner.act(state.inner, self.encode(state.encoder.params, obs))
