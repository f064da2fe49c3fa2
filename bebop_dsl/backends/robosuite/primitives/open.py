"""open(): open the gripper where the hand is."""
from bebop_dsl.backends.robosuite.primitives.base import Primitive


class Open(Primitive):
    """Hold the hand's pose and drive the fingers open for the gripper's open steps."""

    name = "open"
    inputs = ()
    step_limit = 4
    # The goal "o at target, let go of" holds from the first step that the fingers leave o, but
    # half-open fingers still cradle it, and the next call's closing gripper takes it along.
    preemptible = False

    def run(self, inputs, limit, result):
        backend = self.backend
        steps = backend.gripper.open_steps
        hold, yaw = backend.commander.eef_pos(), backend.commander.eef_yaw()
        result.target = hold
        while result.steps < min(limit, steps):
            backend.step(result, hold, yaw, -1.0)
        result.completed = result.steps >= steps

    def done(self, inputs, calls):
        commander = self.backend.commander
        if commander.gripper_dof == 0:
            return True
        # Open = driven apart and holding nothing: fully open takes longer than an open's steps.
        return commander.gripper_command_state() < 0.0 and self.backend.held_entity() is None
