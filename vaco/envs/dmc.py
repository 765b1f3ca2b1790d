"""DeepMind Control tasks seen through pixels, with V-D4RL's settings (the `vaco[pixels]` extra).

`PixelEnv` renders offscreen (MuJoCo's EGL backend by default, which is headless Mesa on a
CPU machine) and returns what V-D4RL's policies saw: a stack of the last 3 frames, channels
first, uint8, ``(9, 84, 84)``, each action repeated 2 simulator steps and the rewards of the
repeats summed, so an episode is 1000 simulator steps, 500 actions. Actions in [-1, 1] are
scaled to the task's bounds. The camera is 0, quadruped's 2, as in V-D4RL's DrQ+BC.

Rendering needs a GL backend, chosen by ``MUJOCO_GL`` before dm_control is imported: vaco
sets ``egl`` unless the user set one. When rendering fails, the error says which of
`BACKENDS` were tried (each in a fresh process) and which work.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np

from vaco.errors import VacoError

FRAME_STACK = 3
"""Frames per observation in V-D4RL's protocol (DrQ+BC's ``frame_stack``)."""
PROTOCOL: dict[str, Any] = {"action_repeat": 2, "frame_stack": FRAME_STACK, "camera_id": 0}
"""V-D4RL's environment settings (DrQ+BC's ``dmc.make``; quadruped uses camera 2)."""
BACKENDS = ("egl", "osmesa", "glfw")
"""MuJoCo's offscreen GL backends, in the order vaco tries them."""
CAMERAS = {"quadruped": 2}
"""V-D4RL's camera per domain (0 otherwise)."""
EXTRA = "pip install 'vaco[pixels]'"


def dm_control_suite() -> Any:
    """dm_control's suite, with a GL backend chosen first; a one-line error without it."""
    os.environ.setdefault("MUJOCO_GL", BACKENDS[0])
    try:
        from dm_control import suite
    except ImportError as exc:
        if importlib.util.find_spec("dm_control") is None:
            raise VacoError(f"pixel environments need dm_control; {EXTRA}") from exc
        raise VacoError(  # installed, but its GL platform would not load
            f"dm_control could not load its renderer ({exc}); check MUJOCO_GL and "
            f"PYOPENGL_PLATFORM (backends: {', '.join(BACKENDS)})"
        ) from exc
    except RuntimeError as exc:  # dm_control refuses an unknown MUJOCO_GL at import
        raise VacoError(f"MUJOCO_GL: {exc}; use one of {', '.join(BACKENDS)}") from exc
    return suite


def working_backends(backends: tuple[str, ...] = BACKENDS) -> list[str]:
    """The backends that render a frame, each tried in a fresh process (a GL backend cannot
    be changed once dm_control is imported)."""
    probe = (
        "from dm_control import suite; "
        "suite.load('cartpole', 'balance').physics.render(8, 8, camera_id=0)"
    )
    found = []
    for backend in backends:
        # dm_control sets PYOPENGL_PLATFORM to the backend it loaded: drop it, or every probe
        # would try the backend that just failed
        env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
        env["MUJOCO_GL"] = backend
        done = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True)
        if done.returncode == 0:
            found.append(backend)
    return found


def _quiet_failed_context() -> None:
    """A GL context that never came up still runs its destructor and exit hook, which fail
    again and print tracebacks after vaco's one-line error; drop those two reports only."""
    previous = sys.unraisablehook

    def hook(report: Any) -> None:
        where = f"{report.object!r} {report.err_msg or ''}"
        if "ContextBase" in where or "_free_at_exit" in where:
            return
        previous(report)

    sys.unraisablehook = hook


def parse_task(task: str) -> tuple[str, str]:
    """``walker_walk``, ``walker-walk`` or ``dm_control/walker-walk-v0`` -> (walker, walk)."""
    name = task.removeprefix("dm_control/")
    name = name.rsplit("-v", 1)[0] if "-v" in name else name
    domain, sep, rest = name.replace("-", "_").partition("_")
    domain = {"cup": "ball_in_cup"}.get(domain, domain)
    if not sep or not rest:
        raise VacoError(f"{task}: name a DeepMind Control task as DOMAIN_TASK (walker_walk)")
    return domain, rest


class _DMCEnv(gym.Env[np.ndarray, np.ndarray]):
    """What the state and pixel views share: one loaded suite task, actions in [-1, 1]
    scaled to its bounds and each repeated ``action_repeat`` simulator steps with the rewards
    summed, its state vector (dm_control's dict of arrays flattened, in the order the task
    returns them), the seeded reset of its random initial state, and closing."""

    def __init__(self, task: str, action_repeat: int, seed: int) -> None:
        suite = dm_control_suite()
        domain, name = parse_task(task)
        if (domain, name) not in suite.ALL_TASKS:
            raise VacoError(f"{task}: not a dm_control suite task; see dm_control.suite.ALL_TASKS")
        self.domain, self.task = domain, f"{domain}_{name}"
        self.action_repeat = action_repeat
        self._env = suite.load(domain, name, task_kwargs={"random": seed}, visualize_reward=False)
        spec = self._env.action_spec()
        self._low, self._high = spec.minimum.astype(np.float64), spec.maximum.astype(np.float64)
        self.action_dim = int(spec.shape[0])
        self.action_space = gym.spaces.Box(-1.0, 1.0, (self.action_dim,), np.float32)
        self.state_dim = sum(int(np.prod(v.shape)) for v in self._env.observation_spec().values())
        self._state = np.zeros(self.state_dim, np.float32)

    def state(self) -> np.ndarray:
        """The state vector of the current step (float32)."""
        return self._state.copy()

    def _keep(self, step: Any) -> None:
        self._state = np.concatenate(
            [np.asarray(v, np.float32).reshape(-1) for v in step.observation.values()]
        )

    def _reset_task(self, seed: int | None) -> None:
        super().reset(seed=seed)
        if seed is not None:  # dm_control's tasks draw their initial states from task.random
            self._env.task.random.seed(seed % 2**32)
        self._keep(self._env.reset())

    def _step_task(self, action: np.ndarray) -> tuple[float, bool, bool]:
        """(summed reward, terminated, truncated) after ``action_repeat`` simulator steps."""
        a = np.clip(np.asarray(action, np.float64), -1.0, 1.0)
        scaled = self._low + (a + 1.0) * 0.5 * (self._high - self._low)
        reward, step = 0.0, None
        for _ in range(self.action_repeat):
            step = self._env.step(scaled)
            reward += float(step.reward or 0.0)
            if step.last():
                break
        assert step is not None
        self._keep(step)
        terminated = bool(step.last() and step.discount == 0.0)
        return reward, terminated, bool(step.last()) and not terminated

    def close(self) -> None:
        """Free the renderer now, not in ``__del__`` at interpreter exit."""
        self._env.close()


class StateEnv(_DMCEnv):
    """One DeepMind Control task observed through its state vector (float32, dm_control's
    observations flattened), with the same action repeat, action scale and episode length
    as `PixelEnv`: what vaco trains its behaviour policies on before recording frames."""

    def __init__(
        self, task: str, action_repeat: int = PROTOCOL["action_repeat"], seed: int = 0
    ) -> None:
        super().__init__(task, action_repeat, seed)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.state_dim,), np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        del options
        self._reset_task(seed)
        return self.state(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        reward, terminated, truncated = self._step_task(action)
        return self.state(), reward, terminated, truncated, {}


class PixelEnv(_DMCEnv):
    """One DeepMind Control task, observed as a stack of rendered frames (a Gymnasium env).
    ``state()`` is the task's state vector at the same step, as `StateEnv` observes it."""

    def __init__(
        self,
        task: str,
        size: int = 84,
        action_repeat: int = PROTOCOL["action_repeat"],
        stack: int = PROTOCOL["frame_stack"],
        camera_id: int | None = None,
        seed: int = 0,
    ) -> None:
        super().__init__(task, action_repeat, seed)
        self.size, self.stack = size, stack
        self.camera_id = CAMERAS.get(self.domain, 0) if camera_id is None else camera_id
        self.observation_shape = (3 * stack, size, size)
        self.observation_space = gym.spaces.Box(0, 255, self.observation_shape, np.uint8)
        self._frames: deque[np.ndarray] = deque(maxlen=stack)

    def frame(self) -> np.ndarray:
        """The current frame, (3, size, size) uint8."""
        try:
            image = self._env.physics.render(self.size, self.size, camera_id=self.camera_id)
        except Exception as exc:  # the GL backend fails at the first render
            _quiet_failed_context()
            backend = os.environ.get("MUJOCO_GL")
            works = working_backends()
            hint = (
                f"set MUJOCO_GL={works[0]}"
                if works
                else "install EGL or OSMesa (libegl1, libosmesa6)"
            )
            raise VacoError(
                f"rendering failed with MUJOCO_GL={backend} ({exc.__class__.__name__}: {exc}); "
                f"tried {', '.join(BACKENDS)}: {', '.join(works) or 'none'} "
                f"{'works' if len(works) == 1 else 'work'}; {hint}"
            ) from exc
        return np.ascontiguousarray(image.transpose(2, 0, 1))

    def observation(self) -> np.ndarray:
        return np.concatenate(self._frames, axis=0)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode's observation: its first frame, repeated ``stack`` times."""
        del options
        self._reset_task(seed)
        first = self.frame()
        self._frames.extend([first] * self.stack)
        return self.observation(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """(observation, summed reward, terminated, truncated, info) after ``action_repeat``
        simulator steps."""
        reward, terminated, truncated = self._step_task(action)
        self._frames.append(self.frame())
        return self.observation(), reward, terminated, truncated, {}
