"""Making environments: `make_env` (Gymnasium ids, gymnasium-robotics registered on demand,
one-line errors), `EvalEnv`, the stored evaluation spec of a dataset (id, keyword arguments,
episode limit, how dict observations flatten, how success is read), and `env_sizes`.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import gymnasium as gym
import numpy as np

from vaco.errors import VacoError

SuccessMetric = Literal["none", "success", "tasks"]
"""How an episode's success is read: not at all, ``info["success"]`` at any step
(AntMaze, Adroit) or the count of Kitchen's completed tasks."""


def _leaves(value: Any, path: str) -> list[tuple[str, np.ndarray]]:
    if isinstance(value, dict):
        return [leaf for key in sorted(value) for leaf in _leaves(value[key], f"{path}/{key}")]
    return [(path, np.asarray(value))]


def flatten_observation(
    obs: Any, keys: tuple[str, ...] | None, name: str, batched: bool = False
) -> np.ndarray:
    """A dict observation as one float32 array: ``keys`` in order, nested dicts under a key
    in sorted key order, each part flattened over its trailing axes (all but the first when
    ``batched``, for a leading time axis). Arrays pass through as float32.
    """
    if not isinstance(obs, dict):
        return np.asarray(obs, np.float32)
    if keys is None:
        raise VacoError(
            f"{name}: dict observations ({', '.join(sorted(obs))}) but no flattening order is "
            "known for this domain; flatten them into a Box dataset first"
        )
    missing = [k for k in keys if k not in obs]
    if missing:
        raise VacoError(
            f"{name}: dict observations lack {missing} (have {sorted(obs)}); "
            "this is not the layout of D4RL's Minari ports"
        )
    parts = [leaf for key in keys for _, leaf in _leaves(obs[key], key)]
    flat = [p.reshape(len(p), -1) if batched else p.reshape(-1) for p in parts]
    return np.concatenate(flat, axis=-1).astype(np.float32)


ROBOTICS_PREFIXES = ("AntMaze", "PointMaze", "Adroit", "FrankaKitchen", "Fetch", "HandManipulate")
"""Environment ids that gymnasium-robotics registers."""
ROBOTICS_HINT = "install the robotics extra: pip install 'vaco[robotics]'"


def _register_robotics(env_id: str) -> None:
    if env_id in gym.registry or not env_id.startswith(ROBOTICS_PREFIXES):
        return
    if importlib.util.find_spec("gymnasium_robotics") is None:
        raise VacoError(f"environment '{env_id}' needs gymnasium-robotics; {ROBOTICS_HINT}")
    import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)


def _remove_maze_model_file(env: gym.Env[Any, Any]) -> None:
    """gymnasium-robotics writes each maze env's MuJoCo model to a new ``ant_maze*.xml`` in
    the temp folder and never removes it; the model is loaded by then, so vaco does."""
    path = getattr(env.unwrapped, "tmp_xml_file_path", None)
    if isinstance(path, str) and os.path.basename(path).startswith("ant_maze"):
        with contextlib.suppress(OSError):
            os.remove(path)


def make_env(env_id: str, **kwargs: Any) -> gym.Env[Any, Any]:
    _register_robotics(env_id)
    try:
        env = gym.make(env_id, **kwargs)
        _remove_maze_model_file(env)
        return env
    except VacoError:
        raise
    except ModuleNotFoundError as exc:
        raise VacoError(
            f"could not make environment '{env_id}': module {exc.name} is missing; {ROBOTICS_HINT}"
        ) from exc
    except Exception as exc:  # gymnasium raises several types for unknown or broken ids
        raise VacoError(
            f"could not make environment '{env_id}' ({type(exc).__name__}: {exc}); "
            "pass an installed Gymnasium id with --env"
        ) from exc


@dataclass(frozen=True)
class EvalEnv:
    """An evaluation environment: id, keyword arguments, episode limit, how its observations
    become vectors, and how an episode's success is read."""

    id: str
    kwargs: dict[str, Any] = field(default_factory=dict)
    max_episode_steps: int | None = None
    obs_keys: tuple[str, ...] | None = None
    success: SuccessMetric = "none"

    def make(self) -> gym.Env[Any, Any]:
        extra = (
            {} if self.max_episode_steps is None else {"max_episode_steps": self.max_episode_steps}
        )
        return make_env(self.id, **self.kwargs, **extra)

    def observe(self, obs: Any) -> np.ndarray:
        return flatten_observation(obs, self.obs_keys, self.id).reshape(-1)

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["obs_keys"] = None if self.obs_keys is None else list(self.obs_keys)
        return data


def env_sizes(env: str | EvalEnv) -> tuple[int, int, np.ndarray, np.ndarray]:
    """(obs_dim, act_dim, action_low, action_high); dict observations count flattened."""
    spec = EvalEnv(env) if isinstance(env, str) else env
    made = spec.make()
    obs_space, act_space = made.observation_space, made.action_space
    made.close()
    if isinstance(obs_space, gym.spaces.Dict):
        obs_dim = len(spec.observe(obs_space.sample()))
    elif isinstance(obs_space, gym.spaces.Box):
        obs_dim = int(np.prod(obs_space.shape))
    else:
        raise VacoError(f"{spec.id}: vaco needs Box or Dict-of-Box observations")
    if not isinstance(act_space, gym.spaces.Box):
        raise VacoError(f"{spec.id}: vaco needs a Box action space")
    return (
        obs_dim,
        int(np.prod(act_space.shape)),
        np.asarray(act_space.low, np.float32).reshape(-1),
        np.asarray(act_space.high, np.float32).reshape(-1),
    )
