"""Shared scaffolding for this project's single-arm tabletop environments (Cleanup, PegInHole).

Follows the shape of robosuite 1.5's manipulation envs (Lift, Stack): the constructor stores
task settings and calls ManipulationEnv; `_load_model` builds the arena, objects and placement
sampler; `_setup_references` caches MuJoCo ids; `_reset_internal` samples a placement from
`self.rng` (so seeding env.rng fixes the episode).
"""
from __future__ import annotations

import numpy as np
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
from robosuite.models.arenas import TableArena
from robosuite.models.tasks import ManipulationTask
from robosuite.utils.observables import Observable


class MapleTabletopEnv(ManipulationEnv):
    """A Panda at a 0.8 × 0.8 table centred at `table_offset` (MAPLE: (-0.075, 0, 0.8))."""

    def __init__(
        self,
        robots,
        table_full_size=(0.8, 0.8, 0.05),
        table_friction=(1.0, 5e-3, 1e-4),
        table_offset=(-0.075, 0.0, 0.8),
        use_object_obs=True,
        reward_scale=1.0,
        reward_shaping=False,
        placement_initializer=None,
        **kwargs,
    ):
        self.table_full_size = table_full_size
        self.table_friction = table_friction
        self.table_offset = np.array(table_offset, dtype=float)
        self.reward_scale = reward_scale
        self.reward_shaping = reward_shaping
        self.use_object_obs = use_object_obs
        self.placement_initializer = placement_initializer
        kwargs.setdefault("base_types", "default")
        super().__init__(robots=robots, **kwargs)

    # -- model -------------------------------------------------------------
    def _make_arena(self):
        """Table arena, robot base placed at the table edge as robosuite's Lift does."""
        xpos = self.robots[0].robot_model.base_xpos_offset["table"](self.table_full_size[0])
        self.robots[0].robot_model.set_base_xpos(xpos)
        arena = TableArena(
            table_full_size=self.table_full_size, table_friction=self.table_friction,
            table_offset=self.table_offset,
        )
        arena.set_origin([0, 0, 0])
        return arena

    @staticmethod
    def _fix_in_world(obj, pos, quat=(1.0, 0.0, 0.0, 0.0)):
        """Place a joint-less object's root body at a world pose before the task merges it."""
        body = obj.get_obj()
        body.set("pos", " ".join(f"{v:.6g}" for v in pos))
        body.set("quat", " ".join(f"{v:.6g}" for v in quat))

    def _build_task(self, arena, objects):
        self.model = ManipulationTask(
            mujoco_arena=arena, mujoco_robots=[r.robot_model for r in self.robots], mujoco_objects=objects,
        )

    # -- helpers -----------------------------------------------------------
    @property
    def _grip_site_pos(self) -> np.ndarray:
        return np.array(self.sim.data.site_xpos[self.robots[0].eef_site_id["right"]])

    def _grasping(self, object_geoms) -> bool:
        return bool(self._check_grasp(gripper=self.robots[0].gripper["right"], object_geoms=object_geoms))

    def _add_observables(self, observables, sensors, modality="object"):
        for s in sensors:
            observables[s.__name__] = Observable(name=s.__name__, sensor=s, sampling_rate=self.control_freq)
        return observables

    def _place_objects(self):
        if self.deterministic_reset:
            return
        for pos, quat, obj in self.placement_initializer.sample().values():
            self.sim.data.set_joint_qpos(obj.joints[0], np.concatenate([np.array(pos), np.array(quat)]))

    def _reset_internal(self):
        super()._reset_internal()
        self._place_objects()

    def reward(self, action=None):
        """`staged_reward` times reward_scale."""
        return self.staged_reward() * (self.reward_scale if self.reward_scale is not None else 1.0)

    def staged_reward(self) -> float:  # pragma: no cover - abstract
        """The task's reward before scaling."""
        raise NotImplementedError
