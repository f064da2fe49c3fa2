"""Environments MAPLE has and robosuite 1.5.2 lacks (registered with robosuite on import)."""
