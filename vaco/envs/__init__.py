"""Small environments of vaco's own, registered with Gymnasium on import, and DeepMind
Control tasks seen through pixels (`vaco.envs.dmc`, imported only when one is made)."""

import gymnasium as gym

from vaco.envs.projectile import PROJECTILE_ENV_ID, ProjectileEnv, register

register()
PIXEL_ENV_ID = "vaco/DMCPixels-v0"
if PIXEL_ENV_ID not in gym.registry:
    gym.register(PIXEL_ENV_ID, entry_point="vaco.envs.dmc:PixelEnv")

__all__ = ["PIXEL_ENV_ID", "PROJECTILE_ENV_ID", "ProjectileEnv", "register"]
