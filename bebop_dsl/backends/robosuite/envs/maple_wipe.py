"""Wipe with the reward of MAPLE's robosuite fork, on top of robosuite 1.5's Wipe.

Upstream's Wipe pays 50 per wiped marker plus shaping terms; MAPLE's fork pays the fraction of
markers wiped plus small reaching/contact terms, 1.5 once the table is clean, normalised so the
maximum is reward_scale. The marker bookkeeping (which markers the tool has wiped) happens
inside upstream's `reward()`, so it is still called every step and its value discarded.

Force terms use the largest end-effector force seen during the current primitive call; the
backend calls `start_primitive()` before each call (MAPLE's `_reset_skill`).
"""
from __future__ import annotations

import numpy as np
from robosuite.environments.manipulation.wipe import Wipe

COMPLETE_REWARD = 1.5
REACH_WEIGHT = 0.05
CONTACT_REWARD = 0.05
FORCE_LIMIT = 60.0
EXCESS_FORCE_PENALTY = 0.01
PRESSURE_THRESHOLD = 0.5
PRESSURE_BONUS = 0.001


class MapleWipe(Wipe):
    """robosuite's Wipe, rewarded as in MAPLE."""

    def start_primitive(self):
        """Start a primitive call: its force terms use the largest force seen from now on."""
        self._primitive_max_force = 0.0

    def _reset_internal(self):
        super()._reset_internal()
        self._primitive_max_force = 0.0

    def _ee_force(self) -> float:
        robot = self.robots[0]
        return max(float(np.linalg.norm(np.array(robot.recent_ee_forcetorques[arm].current[:3])))
                   for arm in robot.arms)

    def reward(self, action=None):
        """MAPLE's Wipe reward, normalised so that its maximum is reward_scale."""
        super().reward(action)  # wipes the markers under the tool (side effect), value unused
        self._primitive_max_force = max(getattr(self, "_primitive_max_force", 0.0), self._ee_force())
        n_wiped = len(self.wiped_markers)
        if n_wiped >= self.num_markers:
            reward = COMPLETE_REWARD
        else:
            reward = n_wiped / self.num_markers
            if self.reward_shaping:
                radius, centroid, _ = self._get_wipe_information()
                eef = self._get_eef_xpos(self.robots[0].arms[0])
                gap_xy = max(float(np.linalg.norm(eef[:2] - centroid[:2])) - radius, 0.0)
                gap_z = max(float(eef[2]) - (self.table_offset[2] + 0.01), 0.0)
                reward += REACH_WEIGHT * (1 - np.tanh(5.0 * (gap_xy + gap_z)))
                if self.sim.data.ncon != 0 and self._has_gripper_contact:
                    reward += CONTACT_REWARD
        if self.reward_shaping:
            force = self._primitive_max_force
            if force > FORCE_LIMIT:
                reward -= EXCESS_FORCE_PENALTY * force
            elif force > PRESSURE_THRESHOLD and self.sim.data.ncon > 1:
                reward += PRESSURE_BONUS * force
        scale = self.reward_scale if self.reward_scale is not None else 1.0
        return reward * scale / COMPLETE_REWARD
