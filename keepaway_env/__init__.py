"""Gymnasium and PettingZoo environments over the keepers' SMDP decisions (docs/environments.md).

Importing the package registers ``keepaway/Keeper-v0`` with Gymnasium; without importing it,
``gymnasium.make("keepaway_env:keepaway/Keeper-v0")`` does the import itself.
"""

from keepaway_env.registration import register_envs

register_envs()
