"""The primitives' constants, in frozen settings objects a backend holds.

A backend reads them from ``backend.constants`` and ``backend.gripper`` on every call, so a
variant for one backend is ``dataclasses.replace`` of its settings (bench/grasp_steps.py varies
the closing steps this way). No robosuite import here: adapters name their gripper settings.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PrimitiveConstants:
    """Distances (m) and turns (rad) the primitives use, MAPLE's unless noted.

    Why each value is what it is: docs/backend-notes.md.
    """

    reach_threshold: float = 0.02  # MAPLE's reach_threshold, used by every "arrived" test
    carry_threshold: float = 0.05  # "arrived" for a carried object, which sways while the arm sags
    lift_hysteresis: float = 0.06  # how far below lift height a call that was LIFTED stays LIFTED
    push_delta_scale: tuple[float, float, float] = (0.25, 0.25, 0.05)  # MAPLE's push delta_xyz_scale
    push_press_depth: float = 0.02  # the push stroke runs this much below its start height
    push_descent_hysteresis: float = 0.05  # a push keeps descending within this of its start in xy
    via_margin: float = 0.05  # push_to heads for via while this much further from the goal than via is
    atomic_max_move: float = 0.05  # per atomic step (MAPLE's OSC output_max)
    atomic_max_turn: float = 0.5  # per atomic step (MAPLE's OSC_POSITION_YAW output_max)


@dataclass(frozen=True)
class GripperSettings:
    """A gripper and the step counts of the primitives that move its fingers.

    Attributes
    ----------
    robosuite_name : str or None
        The gripper model robosuite builds the robot with (None: the robot's own, e.g. Wipe's
        WipingGripper).
    speed : float or None
        How far one control step moves the finger command in [-1, 1]; applied when the
        environment is made (None: the model's own).
    settle_steps : int
        Steps a grasp holds its pose with the gripper still open before closing.
    close_steps : int
        Closing steps before a grasp can be done.
    squeeze_steps : int
        Closing steps with both pads on the object before a grasp is done.
    max_close_steps : int
        Closing steps after which a grasp ends, held or not.
    open_steps : int
        Steps an open takes.
    """

    robosuite_name: str | None
    speed: float | None
    settle_steps: int
    close_steps: int
    squeeze_steps: int
    max_close_steps: int
    open_steps: int


# Measured at 10 Hz on robosuite 1.5.2 (bench/grasp_steps.py): the pads touch the Lift cube on the 3rd closing step.
MAPLE_PANDA_GRIPPER = GripperSettings(
    robosuite_name="MaplePandaGripper", speed=0.5, settle_steps=0, close_steps=4, squeeze_steps=2,
    max_close_steps=8, open_steps=4,
)
