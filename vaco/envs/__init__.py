"""Small environments of vaco's own, registered with Gymnasium on import."""

from vaco.envs.projectile import PROJECTILE_ENV_ID, ProjectileEnv, register

register()

__all__ = ["PROJECTILE_ENV_ID", "ProjectileEnv", "register"]
