"""Registers ``keepaway/Keeper-v0`` with Gymnasium (the install's ``gymnasium.envs`` entry point)."""

from __future__ import annotations


def register_envs() -> None:
    """Called by ``import gymnasium`` through the entry point; safe to call twice."""
    from gymnasium.envs.registration import register, registry
    if "keepaway/Keeper-v0" not in registry:
        register(id="keepaway/Keeper-v0", entry_point="keepaway_env.keeper_env:KeeperEnv",
                 disable_env_checker=False)
