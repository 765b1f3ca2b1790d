"""A trained policy as a NumPy-only artifact.

`export_policy` writes the policy MLP's weights and the run's preprocessing into one ``.npz``;
`NumpyPolicy` loads it and acts with NumPy alone (no JAX, no meta network), mapping raw
environment observations to environment actions.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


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
) -> Path:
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
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".npz", dir=path.parent)
    os.close(fd)
    try:
        np.savez(tmp, **arrays)  # type: ignore[arg-type]
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)
    return path


class NumpyPolicy:
    """``NumpyPolicy.load(path)(obs)`` -> environment action; obs may be (obs_dim,) or (N, obs_dim)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        n = int(arrays["n_layers"])
        self.layers = [(arrays[f"kernel_{i}"], arrays[f"bias_{i}"]) for i in range(n)]
        self.obs_mean, self.obs_std = arrays["obs_mean"], arrays["obs_std"]
        self.low, self.high = arrays["action_low"], arrays["action_high"]

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> NumpyPolicy:
        from vaco.errors import VacoError

        if not Path(path).is_file():
            raise VacoError(f"{path}: no such policy file; give a policy_seedN.npz from a vaco run")
        try:
            with np.load(path, allow_pickle=False) as data:
                return cls({k: data[k] for k in data.files})
        except (OSError, ValueError, KeyError) as exc:
            raise VacoError(
                f"{path}: not a vaco policy file ({exc}); export one with vaco train"
            ) from exc

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = (np.asarray(obs, np.float32) - self.obs_mean) / self.obs_std
        for i, (kernel, bias) in enumerate(self.layers):
            x = x @ kernel + bias
            if i < len(self.layers) - 1:
                x = np.maximum(x, 0.0)
        unit = np.tanh(x)
        return self.low + (unit + 1.0) * 0.5 * (self.high - self.low)
