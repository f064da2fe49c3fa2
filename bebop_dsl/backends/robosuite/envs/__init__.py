"""Environments MAPLE has and robosuite 1.5.2 lacks, one module each.

Importing a module registers its environment with ``robosuite.make``; each adapter names the
module it needs (``EnvDefaults.env_module``), so only the environment in use is imported.
"""
