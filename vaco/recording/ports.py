"""Small Minari datasets in the layout of Minari's D4RL ports, recorded in the real
gymnasium-robotics environments with Minari's own ``DataCollector``.

Remote datasets cannot be downloaded everywhere, so the tests and `benchmarks/domains.py`
record their own: the same environment ids and keyword arguments, dict observations and the
same ``infos`` keys as the ports, with a behaviour of your choice (random by default).

- AntMaze (``D4RL/antmaze/*``): ``AntMaze_*-v4`` as a continuing task without goal resets
  (``continuing_task=True, reset_target=False``), infos ``success``, ``qpos`` (achieved goal
  then the first 13 entries of ``observation``), ``qvel`` (its last 14) and ``goal``; the
  evaluation spec is the same maze with D4RL's fixed start and goal. Odd-numbered episodes
  start within the goal radius, so that even a random behaviour's data has goal rows.
- Adroit (``D4RL/{pen,door,hammer,relocate}/*``): ``AdroitHand*-v1``, Box observations,
  infos ``success`` and ``state`` (the simulator state the ports store to replay episodes).
- Kitchen (``D4RL/kitchen/*``): ``FrankaKitchen-v1`` with the dataset's four tasks, tasks not
  removed when done and no termination on completion (as the ports record), infos ``ctrl``.

Needs the ``vaco[robotics]`` and ``vaco[minari]`` extras.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from copy import deepcopy
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from vaco.data.domains import ADROIT_ENVS, ANTMAZE_EVAL_MAPS, D4RL_ANTMAZE_ENVS, KITCHEN_TASKS
from vaco.envs.make import make_env
from vaco.errors import VacoError

Behaviour = Callable[[Any, np.random.Generator], np.ndarray]
"""Maps an observation (as the environment returns it) and a generator to an action in
[-1, 1] per dimension (scaled to the action space when stepped)."""


def _step_callbacks() -> dict[str, Any]:
    try:
        from minari import StepDataCallback
    except ImportError as exc:
        raise VacoError("recording needs Minari: pip install 'vaco[minari]'") from exc

    class AntMazeInfos(StepDataCallback):
        def __call__(self, env: Any, obs: Any, info: Any, *args: Any, **kwargs: Any) -> Any:
            data = super().__call__(env, obs, info, *args, **kwargs)
            data["info"] = {
                "success": bool(data["info"].get("success", False)),
                "qpos": np.concatenate([obs["achieved_goal"], obs["observation"][:13]]),
                "qvel": obs["observation"][13:],
                "goal": obs["desired_goal"],
            }
            return data

    class AdroitInfos(StepDataCallback):
        def __call__(self, env: Any, obs: Any, info: Any, *args: Any, **kwargs: Any) -> Any:
            data = super().__call__(env, obs, info, *args, **kwargs)
            state = env.unwrapped.get_env_state()
            data["info"] = {
                "success": bool(data["info"].get("success", False)),
                "state": {k: np.asarray(v, np.float64) for k, v in state.items()},
            }
            return data

    class KitchenInfos(StepDataCallback):
        def __call__(self, env: Any, obs: Any, info: Any, *args: Any, **kwargs: Any) -> Any:
            data = super().__call__(env, obs, info, *args, **kwargs)
            data["info"] = {"ctrl": np.asarray(env.unwrapped.robot_env.data.ctrl, np.float64)}
            return data

    return {"antmaze": AntMazeInfos, "adroit": AdroitInfos, "kitchen": KitchenInfos}


def port_env(task: str) -> tuple[str, str, dict[str, Any]]:
    """(domain, env id, kwargs) of a port task: ``antmaze-umaze``, ``pen``, ``kitchen-mixed``."""
    if task.removeprefix("antmaze-") in D4RL_ANTMAZE_ENVS:
        env_id = D4RL_ANTMAZE_ENVS[task.removeprefix("antmaze-")]
        return "antmaze", env_id, {"continuing_task": True, "reset_target": False}
    if task in ADROIT_ENVS:
        return "adroit", ADROIT_ENVS[task], {}
    if task.startswith("kitchen-") and task.split("-", 1)[1] in KITCHEN_TASKS:
        kwargs = {
            "tasks_to_complete": list(KITCHEN_TASKS[task.split("-", 1)[1]]),
            "remove_task_when_completed": False,
            "terminate_on_tasks_completed": False,
        }
        return "kitchen", "FrankaKitchen-v1", kwargs
    raise VacoError(
        f"unknown port task '{task}'; use antmaze-{{{','.join(D4RL_ANTMAZE_ENVS)}}}, "
        f"{', '.join(ADROIT_ENVS)} or kitchen-{{{','.join(KITCHEN_TASKS)}}}"
    )


def record_port(
    task: str,
    dataset_id: str,
    episodes: int,
    max_episode_steps: int,
    seed: int = 0,
    behaviour: Behaviour | None = None,
) -> str:
    """Record ``episodes`` episodes of ``task`` into the local Minari dataset ``dataset_id``
    (under ``MINARI_DATASETS_PATH``) and return the id."""
    import minari
    from minari import DataCollector

    domain, env_id, kwargs = port_env(task)
    if dataset_id in minari.list_local_datasets():
        raise VacoError(f"Minari dataset {dataset_id} already exists; delete it first")
    env = make_env(env_id, max_episode_steps=max_episode_steps, **kwargs)
    collector = DataCollector(env, step_data_callback=_step_callbacks()[domain], record_infos=True)
    rng = np.random.default_rng(seed)
    space = env.action_space
    assert isinstance(space, gym.spaces.Box)
    act_dim, low, high = int(np.prod(space.shape)), space.low, space.high
    act = behaviour or (lambda _obs, g: g.uniform(-1.0, 1.0, act_dim))
    for episode in range(episodes):
        reset_seed, options = seed * 1000 + episode, None
        if domain == "antmaze" and episode % 2 == 1:
            reset_seed, options = _start_at_goal(env, rng, reset_seed)
        obs, _ = collector.reset(seed=reset_seed, options=options)
        for _ in range(max_episode_steps):
            unit = act(obs, rng)
            action = low + (np.clip(unit, -1.0, 1.0) + 1.0) * 0.5 * (high - low)
            obs, _, terminated, truncated, _ = collector.step(action.astype(np.float32))
            if terminated or truncated:
                break
    eval_spec = deepcopy(env.spec)
    assert eval_spec is not None
    if domain == "antmaze":
        size = task.split("-")[1]
        eval_spec.kwargs = {**eval_spec.kwargs, "maze_map": ANTMAZE_EVAL_MAPS[size]}
    collector.create_dataset(
        dataset_id=dataset_id,
        eval_env=eval_spec,
        algorithm_name="random" if behaviour is None else "vaco-behaviour",
        author="vaco",
        author_email="unknown",
        code_permalink="unknown",
        description=f"vaco recording of {task} in the layout of Minari's D4RL port",
    )
    collector.close()
    return dataset_id


@contextmanager
def minari_directory(root: str | Path) -> Iterator[Path]:
    """Minari's datasets under ``root`` (``MINARI_DATASETS_PATH``) while the block runs."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        yield Path(root)
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def _start_at_goal(env: Any, rng: np.random.Generator, first_seed: int) -> tuple[int, Any]:
    """A reset seed and options that start the ant within the goal radius (0.45) of a goal
    in a random free cell: the first of the seeds from ``first_seed`` on whose position
    noise puts start and goal that close."""
    maze_map = env.unwrapped.maze.maze_map
    free = [(r, c) for r, row in enumerate(maze_map) for c, v in enumerate(row) if v != 1]
    cell = np.asarray(free[int(rng.integers(len(free)))])
    options = {"goal_cell": cell, "reset_cell": cell}
    for k in range(200):
        obs, _ = env.reset(seed=first_seed + 7919 * k, options=options)
        if np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]) <= 0.45:
            return first_seed + 7919 * k, options
    return first_seed, options
