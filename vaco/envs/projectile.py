"""The projectile toy of the VACO paper (Appendix I).

A ball leaves height ``h`` (the state, in [0, 10] m) at angle ``theta`` (the action, in
[0, pi/2], exposed as a in [-1, 1] with ``theta = (a + 1) * pi / 4``) with speed 10 m/s under
gravity alone. The episode has one step; its reward is the horizontal distance travelled when
the ball reaches the ground.

Closed forms, with ``v`` the speed and ``g`` gravity:

- flight time ``t = (v sin(theta) + sqrt(v^2 sin^2(theta) + 2 g h)) / g``
- distance ``d = v cos(theta) t``
- best angle ``theta* = arctan(v / sqrt(v^2 + 2 g h))`` (45 degrees at h = 0)
- best distance ``d* = (v / g) sqrt(v^2 + 2 g h)``
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

SPEED = 10.0
GRAVITY = 9.81
MAX_HEIGHT = 10.0
PROJECTILE_ENV_ID = "vaco/Projectile-v0"


def angle_from_action(action: np.ndarray | float) -> np.ndarray:
    return (np.clip(np.asarray(action, np.float64), -1.0, 1.0) + 1.0) * (np.pi / 4.0)


def action_from_angle(angle: np.ndarray | float) -> np.ndarray:
    return np.asarray(angle, np.float64) / (np.pi / 4.0) - 1.0


def distance(height: np.ndarray | float, angle: np.ndarray | float) -> np.ndarray:
    """Horizontal distance of a launch from ``height`` at ``angle`` (radians)."""
    h, th = np.asarray(height, np.float64), np.asarray(angle, np.float64)
    vy = SPEED * np.sin(th)
    t = (vy + np.sqrt(vy**2 + 2.0 * GRAVITY * h)) / GRAVITY
    return SPEED * np.cos(th) * t


def optimal_angle(height: np.ndarray | float) -> np.ndarray:
    h = np.asarray(height, np.float64)
    return np.arctan(SPEED / np.sqrt(SPEED**2 + 2.0 * GRAVITY * h))


def optimal_distance(height: np.ndarray | float) -> np.ndarray:
    h = np.asarray(height, np.float64)
    return (SPEED / GRAVITY) * np.sqrt(SPEED**2 + 2.0 * GRAVITY * h)


def mean_optimal_distance() -> float:
    """E[d*(h)] for h ~ U[0, 10]: the reference max score (closed-form integral)."""
    a = SPEED**2
    b = 2.0 * GRAVITY
    integral = (SPEED / GRAVITY) * (2.0 / (3.0 * b)) * ((a + b * MAX_HEIGHT) ** 1.5 - a**1.5)
    return float(integral / MAX_HEIGHT)


def test_heights(n: int = 100) -> np.ndarray:
    """The paper's evaluation protocol: ``n`` evenly spaced heights over [0, 10]."""
    return np.linspace(0.0, MAX_HEIGHT, n)


class ProjectileEnv(gym.Env[np.ndarray, np.ndarray]):
    """One-step launch task. ``reset(options={"height": h})`` fixes the height."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(0.0, MAX_HEIGHT, shape=(1,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._height = 0.0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if options and "height" in options:
            self._height = float(np.clip(options["height"], 0.0, MAX_HEIGHT))
        else:
            self._height = float(self.np_random.uniform(0.0, MAX_HEIGHT))
        return np.array([self._height], np.float32), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        angle = float(angle_from_action(np.asarray(action).reshape(-1)[0]))
        reward = float(distance(self._height, angle))
        info = {"optimal_distance": float(optimal_distance(self._height))}
        return np.array([0.0], np.float32), reward, True, False, info


def register() -> None:
    if PROJECTILE_ENV_ID not in gym.registry:
        gym.register(id=PROJECTILE_ENV_ID, entry_point="vaco.envs.projectile:ProjectileEnv")


def projectile_arrays(
    seed: int = 0, n_heights: int = 500, angles_per_height: int = 4
) -> dict[str, np.ndarray]:
    """The paper's offline dataset: random heights, random angles each (2000 samples)."""
    rng = np.random.default_rng(seed)
    heights = rng.uniform(0.0, MAX_HEIGHT, n_heights)
    h = np.repeat(heights, angles_per_height)
    return _launches(h, rng.uniform(0.0, np.pi / 2.0, len(h)))


MEDIUM_OFFSET_DEG = 20.0
NOISE_DEG = 2.0


MEDIUM_EXPERT_CYCLE = ("expert", "expert", "medium", "medium")
"""The behaviour of each row of `medium_expert_arrays`, repeating."""


def medium_expert_arrays(seed: int = 0, n_heights: int = 500) -> dict[str, np.ndarray]:
    """A mixture with known quality, shaped like D4RL's medium-expert: at each random height,
    two launches of an expert (the optimal angle) and two of a medium policy (20 degrees too
    steep, about 80% of the optimal distance), each with 2 degrees of noise. Rows alternate
    expert, expert, medium, medium."""
    rng = np.random.default_rng(seed)
    h = np.repeat(rng.uniform(0.0, MAX_HEIGHT, n_heights), 4)
    medium = np.asarray([t == "medium" for t in MEDIUM_EXPERT_CYCLE], np.float64)
    offset = np.tile(medium, n_heights) * np.radians(MEDIUM_OFFSET_DEG)
    noise = rng.normal(0.0, np.radians(NOISE_DEG), len(h))
    angles = np.clip(optimal_angle(h) + offset + noise, 0.0, np.pi / 2.0)
    return _launches(h, angles)


def _launches(h: np.ndarray, angles: np.ndarray) -> dict[str, np.ndarray]:
    n = len(h)
    obs = h[:, None].astype(np.float32)
    return {
        "observations": obs,
        "actions": action_from_angle(angles)[:, None].astype(np.float32),
        "rewards": distance(h, angles).astype(np.float32),
        "next_observations": np.zeros_like(obs),
        "terminals": np.ones(n, np.float32),
        "timeouts": np.zeros(n, np.float32),
    }
