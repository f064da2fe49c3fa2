"""Cleanup: MAPLE's tidy-the-table task, rebuilt on robosuite 1.5 (which lacks it).

One small red box ("spam") must be picked up and dropped into a bin at the table's back-left
corner; one flat green box ("jello", too wide to grasp comfortably) must be pushed to a target
spot at table-local (-0.15, +0.15). Success needs both. The reward is MAPLE's: a staged
pick-and-place term (reach, grasp, lift, hover over the bin; 1 once in the bin) plus a dense
push term 1 - tanh(5 d_push), times reward_scale (maximum 2 × reward_scale).
"""
from __future__ import annotations

import numpy as np
from robosuite.models.objects import BoxObject, CompositeObject
from robosuite.utils.mjcf_utils import CustomMaterial
from robosuite.utils.observables import sensor
from robosuite.utils.placement_samplers import UniformRandomSampler
from robosuite.utils.transform_utils import convert_quat

from bebop_dsl.backends.robosuite.envs.tabletop import MapleTabletopEnv

BIN_TABLE_LOCAL = np.array([-0.175, -0.175, 0.0])  # bin body, relative to the table body centre
BIN_HALF_XY = np.array([0.10, 0.15])  # in_bin test half extents
PUSH_TARGET_TABLE_LOCAL = np.array([-0.15, 0.15])
PUSH_SUCCESS_RADIUS = 0.10
LIFT_ABOVE_TABLE_BODY = 0.15  # r_lift target height above the table body centre


def make_bin(name="bin"):
    """Open-top bin: floor 0.20 × 0.30 with 0.10-high walls (MAPLE's table_arena_box.xml bin)."""
    floor = (0.10, 0.15, 0.02)
    wall_y = (0.11, 0.01, 0.05)
    wall_x = (0.01, 0.15, 0.05)
    sizes = [floor, wall_y, wall_y, wall_x, wall_x]
    centres = [(0, 0, 0.02), (0, 0.15, 0.05), (0, -0.15, 0.05), (0.10, 0, 0.05), (-0.10, 0, 0.05)]
    return CompositeObject(
        name=name, total_size=(0.11, 0.16, 0.05), geom_types=["box"] * 5, geom_sizes=sizes,
        geom_locations=centres, geom_names=["floor", "wall_py", "wall_ny", "wall_px", "wall_nx"],
        geom_rgbas=[[0.45, 0.35, 0.25, 1]] * 5, geom_frictions=[(1, 0.005, 0.0001)] * 5,
        locations_relative_to_center=True, joints=None, density=1000.0,
    )


class Cleanup(MapleTabletopEnv):
    """MAPLE's Cleanup with one pick-and-place object (spam) and one push object (jello)."""

    def __init__(self, robots, table_offset=(-0.075, 0.0, 0.8), **kwargs):
        super().__init__(robots, table_offset=table_offset, **kwargs)

    def _load_model(self):
        super()._load_model()
        arena = self._make_arena()
        red = CustomMaterial(texture="WoodRed", tex_name="redwood", mat_name="redwood_mat",
                             tex_attrib={"type": "cube"}, mat_attrib={"specular": "0.4", "shininess": "0.1"})
        green = CustomMaterial(texture="WoodGreen", tex_name="greenwood", mat_name="greenwood_mat",
                               tex_attrib={"type": "cube"}, mat_attrib={"specular": "0.4", "shininess": "0.1"})
        self.spam = BoxObject(name="obj_pnp_0", size=0.75 * np.array([0.04, 0.022, 0.033]),
                              rgba=[1, 0, 0, 1], material=red, rng=self.rng)
        self.jello = BoxObject(name="obj_push_0", size=1.2 * np.array([0.035, 0.0425, 0.0125]),
                               rgba=[0, 1, 0, 1], material=green, rng=self.rng)
        self.pnp_objs, self.push_objs = [self.spam], [self.jello]
        self.bin = make_bin()
        table_body_centre = self.table_offset - np.array([0, 0, self.table_full_size[2] / 2])
        self._fix_in_world(self.bin, table_body_centre + BIN_TABLE_LOCAL)
        if self.placement_initializer is None:
            self.placement_initializer = UniformRandomSampler(
                name="ObjectSampler", mujoco_objects=self.pnp_objs + self.push_objs,
                x_range=[0.0, 0.16], y_range=[-0.16, 0.16], rotation=None,
                ensure_object_boundary_in_range=False, ensure_valid_placement=True,
                reference_pos=self.table_offset, z_offset=0.01, rng=self.rng,
            )
        self._build_task(arena, self.pnp_objs + self.push_objs + [self.bin])

    def _setup_references(self):
        super()._setup_references()
        body = self.sim.model.body_name2id
        self.pnp_body_ids = [body(o.root_body) for o in self.pnp_objs]
        self.push_body_ids = [body(o.root_body) for o in self.push_objs]
        self.bin_body_id = body(self.bin.root_body)
        self.table_body_id = body("table")

    def _setup_observables(self):
        observables = super()._setup_observables()
        if not self.use_object_obs:
            return observables
        ids = lambda: self.pnp_body_ids + self.push_body_ids  # noqa: E731  pnp objects first

        @sensor(modality="object")
        def obj_pos(obs_cache):
            return np.concatenate([self.sim.data.body_xpos[i] for i in ids()])

        @sensor(modality="object")
        def obj_quat(obs_cache):
            return np.concatenate([convert_quat(np.array(self.sim.data.body_xquat[i]), to="xyzw") for i in ids()])

        return self._add_observables(observables, [obj_pos, obj_quat])

    # -- geometry tests ----------------------------------------------------
    @property
    def bin_pos(self) -> np.ndarray:
        """The bin body's world position."""
        return np.array(self.sim.data.body_xpos[self.bin_body_id])

    @property
    def push_target(self) -> np.ndarray:
        """Where the jello must be pushed (world xy)."""
        return self.table_offset[:2] + PUSH_TARGET_TABLE_LOCAL

    def in_bin(self, pos) -> bool:
        """Whether a position is inside the bin, below its rim."""
        d = np.abs(np.asarray(pos)[:2] - self.bin_pos[:2])
        return bool(np.all(d < BIN_HALF_XY) and pos[2] < self.table_offset[2] + 0.05)

    def push_distance(self, body_id) -> float:
        """A body's xy distance from the push target."""
        return float(np.linalg.norm(self.sim.data.body_xpos[body_id][:2] - self.push_target))

    def _check_success(self):
        pnp = all(self.in_bin(self.sim.data.body_xpos[i]) for i in self.pnp_body_ids)
        push = all(self.push_distance(i) <= PUSH_SUCCESS_RADIUS for i in self.push_body_ids)
        return pnp and push

    # -- reward ------------------------------------------------------------
    def _pnp_stage_reward(self, obj, body_id) -> float:
        grip = self._grip_site_pos
        pos = np.array(self.sim.data.body_xpos[body_id])
        r_reach = 0.1 * (1 - np.tanh(10.0 * np.linalg.norm(grip - pos)))
        grasped = self._grasping(obj)
        r_grasp = 0.35 * grasped
        r_lift = r_hover = 0.0
        if grasped:
            z_target = self.sim.data.body_xpos[self.table_body_id][2] + LIFT_ABOVE_TABLE_BODY
            r_lift = 0.35 + 0.15 * (1 - np.tanh(15.0 * max(z_target - pos[2], 0.0)))
            r_hover = r_lift + 0.2 * (1 - np.tanh(10.0 * np.linalg.norm(self.bin_pos[:2] - pos[:2])))
        return max(r_reach, r_grasp, r_lift, r_hover)

    def staged_reward(self) -> float:
        """MAPLE's reward before scaling: pick-and-place stages plus the dense push term."""
        in_bin = [self.in_bin(self.sim.data.body_xpos[i]) for i in self.pnp_body_ids]
        rew_pnp = float(sum(in_bin))
        if self.reward_shaping:
            pending = [self._pnp_stage_reward(o, i)
                       for o, i, done in zip(self.pnp_objs, self.pnp_body_ids, in_bin) if not done]
            rew_pnp += max(pending, default=0.0)
        rew_push = sum(1 - np.tanh(5.0 * self.push_distance(i)) for i in self.push_body_ids)
        return rew_pnp + float(rew_push)
