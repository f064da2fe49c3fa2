"""Environments MAPLE has and robosuite 1.5.2 lacks. Importing registers them with robosuite.make."""
from bebop_dsl.backends.robosuite.envs.cleanup import Cleanup
from bebop_dsl.backends.robosuite.envs.maple_pick_place import MaplePickPlaceCan
from bebop_dsl.backends.robosuite.envs.maple_stack import MapleStack
from bebop_dsl.backends.robosuite.envs.maple_wipe import MapleWipe
from bebop_dsl.backends.robosuite.envs.peg_in_hole import PegInHole

__all__ = ["Cleanup", "MaplePickPlaceCan", "MapleStack", "MapleWipe", "PegInHole"]
