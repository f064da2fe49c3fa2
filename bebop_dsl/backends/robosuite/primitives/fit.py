"""fit(frame, offset, yaw): a reach that also turns the held object to the frame's heading."""
import numpy as np

from bebop_dsl.backends.robosuite.controller import YAW_TOLERANCE, wrap_angle
from bebop_dsl.backends.robosuite.primitives.reach import Reach


MAX_TURN = np.pi / 2  # rad: a longer turn with a payload in hand takes a whole call and drives the wrist to its limit


def _rotate_xy(vector: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1], vector[2]])


class Fit(Reach):
    """Carry the held object to pos(frame) + Rz(yaw(frame)) · offset, turning it on the way so
    that its heading is the frame's plus `yaw`, up to the frame's symmetry.

    A square nut goes onto a square peg only at the peg's heading give or take a few degrees;
    the plain reach keeps whatever heading the grasp left it at. Of the headings the frame's
    symmetry makes equivalent (four for a square peg), the call turns to the one that leaves
    the hand nearest the arm's base: held by its handle, a nut turned the other way would put
    the hand out of reach. A round frame asks for no turn, and the call is then a plain reach.
    """

    name = "fit"
    inputs = ("frame", "offset", "yaw")

    def run(self, inputs, limit, result):
        self._heading_goal = self.heading_goal(inputs, self.backend.carried_entity())
        super().run(inputs, limit, result)

    def heading_goal(self, inputs, held) -> float | None:
        """The world heading the held object should end at (None: no turn asked)."""
        backend, frame = self.backend, inputs["frame"]
        if held is None or frame == "none" or not backend.commander.uses_yaw:
            return None
        period = backend.entities.yaw_period(backend.entity(frame))
        if period is None:
            return None
        now = backend.entities.yaw(held)
        least = (backend.yaw(frame) + float(inputs["yaw"]) - now + period / 2) % period - period / 2
        turns = [least + k * period for k in range(-4, 5) if abs(least + k * period) <= MAX_TURN + 1e-9]
        carry = backend.commander.eef_pos() - backend.entities.pos(held)
        aim, base = self.target(inputs), np.asarray(backend.env.robots[0].base_pos, float)

        def hand_to_base(turn):
            return float(np.linalg.norm((aim + _rotate_xy(carry, turn) - base)[:2]))

        return now + min(turns, key=lambda turn: (round(hand_to_base(turn), 4), abs(turn)))

    def turn_error(self, held) -> float:
        """How far the held object is from the heading goal (0: no turn asked)."""
        if self._heading_goal is None or held is None:
            return 0.0
        return wrap_angle(self._heading_goal - self.backend.entities.yaw(held))

    def hand_goal(self, inputs, held, waypoint, carry, start_yaw: float):
        # The payload turns with the hand about the hand's axis: turn the frozen carry vector too.
        heading = self.backend.commander.eef_yaw()
        return waypoint + _rotate_xy(carry, wrap_angle(heading - start_yaw)), heading + self.turn_error(held)

    def turned(self, inputs, held) -> bool:
        return abs(self.turn_error(held)) <= YAW_TOLERANCE / 2
