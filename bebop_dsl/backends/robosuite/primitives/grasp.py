"""grasp(object, offset, yaw): approach with the gripper open, then close on the object."""
import numpy as np

from bebop_dsl.backends.robosuite.controller import nearest_heading, wrap_half_turn
from bebop_dsl.backends.robosuite.primitives.base import Approach, Primitive


class Grasp(Primitive):
    """Approach open, settle, close (MAPLE's grasp); the heading is relative to the object's.

    A fixture's part (a door lever) is hooked, not pinched: its grasp ends after the plain
    close and is judged at the pose the call aimed at.
    """

    name = "grasp"
    inputs = ("object", "offset", "yaw")
    step_limit = 20

    def aim_key(self, inputs):
        return (inputs["object"], tuple(np.asarray(inputs["offset"], float)), float(inputs["yaw"]))

    def pose(self, obj: str, offset, yaw: float, clip: bool = True):
        """Where a grasp of `obj` puts the gripper, and the gripper heading.

        The offset is in the object's frame. The call clips the aim into grasp_bounds (the
        afforded region, MAPLE); the completion test does not (`clip=False`), since once lifted
        the object is legitimately above it.
        """
        backend = self.backend
        target = backend.in_frame_of(obj, offset)
        if clip:
            target = np.clip(target, *backend.settings.grasp_bounds)
        if not backend.commander.uses_yaw:
            return target, 0.0
        goal_yaw = backend.yaw(obj) + float(yaw)
        turn = backend.adapter.entities[backend.entity(obj)].grasp_yaw
        if turn:  # the fingers close across this entity's grasp point at a turn from its heading
            goal_yaw += turn
        period = backend.grasp_period(obj)
        if period is not None and period < np.pi:
            # Same grasp at the nearest equivalent heading: a long turn drags the fingers sideways.
            goal_yaw = nearest_heading(goal_yaw, backend.commander.eef_yaw(), period)
        return target, wrap_half_turn(goal_yaw)

    def run(self, inputs, limit, result):
        backend, gripper = self.backend, self.backend.gripper
        obj = inputs["object"]
        target, goal_yaw = self.pose(obj, inputs["offset"], inputs["yaw"])
        result.target = target
        approach = Approach(target, backend.settings.lift_height, backend.constants)
        arrived, descending, settled, closed, held_for = False, False, 0, 0, 0
        hooked = backend.entities.is_hooked(backend.entity(obj))
        while result.steps < limit:
            if not arrived:
                if not descending:
                    # Follow the object until the descent (a reset still drops it); then the aim is fixed.
                    target, goal_yaw = self.pose(obj, inputs["offset"], inputs["yaw"])
                    approach.goal = target
                stage, waypoint = approach(backend.commander.eef_pos(), backend.yaw_ok(goal_yaw))
                descending = stage in ("HOVERING", "REACHED", "DIRECT")
                arrived = stage == "REACHED"
                if not arrived:
                    backend.step(result, waypoint, goal_yaw, -1.0)
                    continue
            if settled < gripper.settle_steps:  # let the arm stop before the fingers move
                settled += 1
                backend.step(result, target, goal_yaw, -1.0)
                continue
            closed += 1
            backend.step(result, target, goal_yaw, 1.0)
            held_for = held_for + 1 if backend.observe("holding", obj) else 0
            # A thin rim is pinched later than a cube's face: keep closing until it has been held a while.
            if closed >= gripper.close_steps and (
                    hooked or held_for >= gripper.squeeze_steps or closed >= gripper.max_close_steps):
                result.completed = True
                if hooked:
                    self.remember_aim(inputs, target)
                return

    def done(self, inputs, calls):
        backend, constants = self.backend, self.backend.constants
        obj = inputs["object"]
        target, goal_yaw = self.pose(obj, inputs["offset"], inputs["yaw"], clip=False)
        # Hooking a lever presses it down: after a call, judge the pose at the aim that call fixed.
        aim = self.aim_of_last_call(inputs, calls)
        if aim is not None:
            target = aim
        holding = backend.observe("holding", obj)
        # A held object is pulled into the closing fingers by a few cm: held, the test is the carry's.
        tolerance = constants.carry_threshold if holding else constants.reach_threshold
        return bool(
            np.linalg.norm(backend.commander.eef_pos() - target) < tolerance
            and backend.yaw_ok(goal_yaw, obj)
            and backend.commander.gripper_command_state() > 0.0
            and (holding or backend.entities.is_hooked(backend.entity(obj))))
