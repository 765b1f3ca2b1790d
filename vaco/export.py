"""A trained policy as a NumPy-only artifact.

`export_policy` writes the policy MLP's weights and the run's preprocessing into one ``.npz``;
`NumpyPolicy` loads it and acts with NumPy alone (no JAX, no meta network), mapping raw
environment observations to environment actions.

A *Gaussian* file (SAC's actor, ``gaussian = 1``) has twice the action size at its last layer:
the mean of the pre-tanh action, then its log-std. Calling the policy acts with ``tanh(mean)``;
`NumpyPolicy.sample` draws ``tanh(mean + std * noise)``, as SAC acts while it trains.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from vaco.errors import VacoError
from vaco.io import atomic_write


def _dense_layers(policy_params: Any) -> list[tuple[np.ndarray, np.ndarray]]:
    """The policy's Dense layers in order, from Flax's nested params."""
    mlp = policy_params["params"]["MLP_0"]
    names = sorted(mlp, key=lambda n: int(n.split("_")[1]))
    return [(np.asarray(mlp[n]["kernel"]), np.asarray(mlp[n]["bias"])) for n in names]


def export_policy(
    path: str | os.PathLike[str],
    policy_params: Any,
    obs_mean: np.ndarray,
    obs_std: np.ndarray,
    action_low: np.ndarray,
    action_high: np.ndarray,
    log_std_bounds: tuple[float, float] | None = None,
) -> Path:
    """``log_std_bounds`` marks a Gaussian policy whose last layer also gives the log-std."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {
        "obs_mean": np.asarray(obs_mean, np.float32),
        "obs_std": np.asarray(obs_std, np.float32),
        "action_low": np.asarray(action_low, np.float32),
        "action_high": np.asarray(action_high, np.float32),
    }
    layers = _dense_layers(policy_params)
    for i, (kernel, bias) in enumerate(layers):
        arrays[f"kernel_{i}"], arrays[f"bias_{i}"] = kernel, bias
    arrays["n_layers"] = np.asarray(len(layers))
    if log_std_bounds is not None:
        arrays["gaussian"] = np.asarray(1)
        arrays["log_std_bounds"] = np.asarray(log_std_bounds, np.float32)
    return atomic_write(path, lambda tmp: np.savez(tmp, **arrays))  # type: ignore[arg-type]


class NumpyPolicy:
    """``NumpyPolicy.load(path)(obs)`` -> environment action; obs may be (obs_dim,) or (N, obs_dim)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        n = int(arrays["n_layers"])
        self.layers = [(arrays[f"kernel_{i}"], arrays[f"bias_{i}"]) for i in range(n)]
        self.obs_mean, self.obs_std = arrays["obs_mean"], arrays["obs_std"]
        self.low, self.high = arrays["action_low"], arrays["action_high"]
        self.gaussian = bool(arrays.get("gaussian", 0))
        self.log_std_bounds = arrays.get("log_std_bounds")

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> NumpyPolicy:
        if not Path(path).is_file():
            raise VacoError(f"{path}: no such policy file; give a policy_seedN.npz from a vaco run")
        try:
            with np.load(path, allow_pickle=False) as data:
                return cls({k: data[k] for k in data.files})
        except (OSError, ValueError, KeyError) as exc:
            raise VacoError(
                f"{path}: not a vaco policy file ({exc}); export one with vaco train"
            ) from exc

    @property
    def act_dim(self) -> int:
        return int(self.low.shape[0])

    def _head(self, obs: np.ndarray) -> np.ndarray:
        x = (np.asarray(obs, np.float32) - self.obs_mean) / self.obs_std
        for i, (kernel, bias) in enumerate(self.layers):
            x = x @ kernel + bias
            if i < len(self.layers) - 1:
                x = np.maximum(x, 0.0)
        return x

    def _to_env(self, unit: np.ndarray) -> np.ndarray:
        return self.low + (unit + 1.0) * 0.5 * (self.high - self.low)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._to_env(np.tanh(self._head(obs)[..., : self.act_dim]))

    def sample(self, obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """A stochastic action of a Gaussian policy, with noise from ``rng``."""
        if not self.gaussian or self.log_std_bounds is None:
            raise VacoError("this policy file is deterministic; sampling needs a SAC snapshot")
        out = self._head(obs)
        mean, log_std = out[..., : self.act_dim], out[..., self.act_dim :]
        log_std = np.clip(log_std, self.log_std_bounds[0], self.log_std_bounds[1])
        noise = rng.standard_normal(mean.shape).astype(np.float32)
        return self._to_env(np.tanh(mean + np.exp(log_std) * noise))
