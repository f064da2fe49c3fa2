"""Stack with the shaped reward of MAPLE's robosuite fork, the reward the paper's Stack results used.

Upstream 1.5 pays for stacking only once the red cube rests on the green one *and* has been
let go (2.0, scaled by reward_scale / 2). Until then its best stage is lifting plus aligning,
whose aligning term 0.5·(1 − tanh(d)) is nearly flat over the table (0.475 at 5 cm, 0.45 at
10 cm), so a red cube held *on* the green one scores the same as one held beside it, and
releasing it anywhere but on top loses reward: for BO the placing reach has no signal to
follow. MAPLE adds a stage for "lifted and touching the green cube", 2.5 while still held,
plus a full-stacking bonus of 2.0 once released, and scales by reward_scale / 3. Success is
the same in both: touching, lifted, not held.
"""
from __future__ import annotations

from robosuite.environments.manipulation.stack import Stack

TOUCHING = 2.5
FULL_STACKING_BONUS = 2.0
MAX_SHAPED = 3.0  # MAPLE's normaliser: reward × reward_scale / 3


class MapleStack(Stack):
    """robosuite's Stack with MAPLE's staged reward (a stage for holding red on green, a bonus for letting go)."""

    def staged_rewards(self):
        """(reach, lift, stack) stage rewards; stack is 2.5 for red lifted onto green, 4.5 once released."""
        r_reach, r_lift, _ = super().staged_rewards()  # r_lift > 0 means the red cube is lifted
        if r_lift <= 0 or not self.check_contact(self.cubeA, self.cubeB):
            return r_reach, r_lift, 0.0
        held = self._check_grasp(gripper=self.robots[0].gripper, object_geoms=self.cubeA)
        return r_reach, r_lift, TOUCHING + (0.0 if held else FULL_STACKING_BONUS)

    def reward(self, action=None):
        """The best stage reached, times reward_scale / 3 (MAPLE's normaliser)."""
        r_reach, r_lift, r_stack = self.staged_rewards()
        if self.reward_shaping:
            reward = max(r_reach, r_lift, r_stack)
        else:
            reward = MAX_SHAPED if self._check_success() else 0.0
        if self.reward_scale is not None:
            reward *= self.reward_scale / MAX_SHAPED
        return reward

    def _check_success(self):
        return self.staged_rewards()[2] > TOUCHING
