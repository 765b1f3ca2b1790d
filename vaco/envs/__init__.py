"""Small environments of vaco's own, registered with Gymnasium on import, and DeepMind
Control tasks (`vaco.envs.dmc`, imported only when one is made): seen through pixels as
``vaco/DMCPixels-v0`` (``task=...``), and through their state vectors as
``vaco/dmc-TASK-v0`` (`state_env_id`), which vaco's behaviour policies train on."""

import gymnasium as gym

from vaco.envs.projectile import PROJECTILE_ENV_ID, ProjectileEnv, register

register()
PIXEL_ENV_ID = "vaco/DMCPixels-v0"
if PIXEL_ENV_ID not in gym.registry:
    gym.register(PIXEL_ENV_ID, entry_point="vaco.envs.dmc:PixelEnv")
STATE_TASKS = ("walker_walk", "cheetah_run", "humanoid_walk", "cartpole_balance")
"""V-D4RL's three tasks, and a cheap one for tests; `state_env_id` registers any other."""


def state_env_id(task: str) -> str:
    """The Gymnasium id of a suite task's state env (``walker_walk`` ->
    ``vaco/dmc-walker_walk-v0``), registered here if it is not yet."""
    env_id = f"vaco/dmc-{task}-v0"
    if env_id not in gym.registry:
        gym.register(env_id, entry_point="vaco.envs.dmc:StateEnv", kwargs={"task": task})
    return env_id


for _task in STATE_TASKS:
    state_env_id(_task)

__all__ = ["PIXEL_ENV_ID", "PROJECTILE_ENV_ID", "ProjectileEnv", "register", "state_env_id"]
