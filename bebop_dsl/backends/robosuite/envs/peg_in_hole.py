"""PegInHole (single arm): MAPLE's insertion task, rebuilt on robosuite 1.5 (which lacks it).

A 0.25 m square peg (green tip box + main box) lies on the table; a block with a 6 × 6 cm
through-hole stands at the table's right edge (world y ≈ -0.30), its hole axis along world y.
Success: the peg's axis is aligned with the hole (cos > 0.95), within 5 cm of the axis and at
most 5 cm along it from the block centre. Dense reward (MAPLE): reach the tip, grasp the tip,
then an alignment term; 1 on success; times reward_scale.
"""
from __future__ import annotations

import numpy as np
from robosuite.models.objects import CompositeObject
from robosuite.utils.observables import sensor
from robosuite.utils.placement_samplers import UniformRandomSampler
from robosuite.utils.transform_utils import convert_quat

from bebop_dsl.backends.robosuite.envs.tabletop import MapleTabletopEnv

BLOCK_TABLE_LOCAL = np.array([0.0, -0.30, 0.125])
BLOCK_QUAT_WXYZ = (0.7071068, 0.0, 0.0, -0.7071068)  # yaw -90°: block x -> world -y


def make_peg(name="peg"):
    """Free peg: main box half (0.075, 0.02, 0.02) at the origin, tip box half (0.025, 0.02, 0.02) at x -0.10."""
    return CompositeObject(
        name=name, total_size=(0.10, 0.02, 0.02), geom_types=["box", "box"],
        geom_sizes=[(0.075, 0.02, 0.02), (0.025, 0.02, 0.02)],
        # total box spans x -0.125..0.075, so its centre is 0.025 behind the main box centre
        geom_locations=[(0.025, 0.0, 0.0), (-0.075, 0.0, 0.0)], geom_names=["main", "tip"],
        geom_rgbas=[[0.6, 0.4, 0.2, 1], [0.1, 0.8, 0.1, 1]], geom_frictions=[(0.95, 0.3, 0.2)] * 2,
        geom_condims=[4, 4], density=100.0, solref=(0.02, 1.0), solimp=(0.998, 0.998, 0.001),
        locations_relative_to_center=True,
        joints=[{"type": "free", "damping": "0.0005"}],
        sites=[{"name": "tip_site", "pos": "-0.075 0 0", "size": "0.005", "rgba": "0 1 0 0"},
               {"name": "center_site", "pos": "0.025 0 0", "size": "0.005", "rgba": "1 0 0 0"}],
    )


def make_hole_block(name="block"):
    """Block with a square through-hole along its local x axis (centre at the body origin)."""
    sizes = [(0.08, 0.085, 0.10), (0.08, 0.085, 0.10), (0.08, 0.03, 0.035), (0.08, 0.03, 0.035)]
    centres = [(0, 0.115, 0), (0, -0.115, 0), (0, 0, -0.065), (0, 0, 0.065)]
    return CompositeObject(
        name=name, total_size=(0.08, 0.20, 0.10), geom_types=["box"] * 4, geom_sizes=sizes,
        geom_locations=centres, geom_names=["wall_p", "wall_n", "bottom", "top"],
        geom_rgbas=[[0.55, 0.55, 0.6, 1]] * 4, geom_frictions=[(1, 0.005, 0.0001)] * 4,
        locations_relative_to_center=True, joints=None, density=1000.0,
    )


class PegInHole(MapleTabletopEnv):
    """MAPLE's single-arm PegInHole (the block is fixed to the table)."""

    def __init__(self, robots, table_offset=(-0.075, 0.0, 0.8), limit_init_ori=True, **kwargs):
        self.limit_init_ori = limit_init_ori
        super().__init__(robots, table_offset=table_offset, **kwargs)

    def _load_model(self):
        super()._load_model()
        arena = self._make_arena()
        self.peg = make_peg()
        self.hole = make_hole_block()
        table_body_centre = self.table_offset - np.array([0, 0, self.table_full_size[2] / 2])
        self._fix_in_world(self.hole, table_body_centre + BLOCK_TABLE_LOCAL, BLOCK_QUAT_WXYZ)
        rotation = (-np.pi / 2 - 3 * np.pi / 8, -np.pi / 2 + 3 * np.pi / 8) if self.limit_init_ori else None
        if self.placement_initializer is None:
            self.placement_initializer = UniformRandomSampler(
                name="ObjectSampler", mujoco_objects=[self.peg], x_range=[-0.08, 0.08],
                y_range=[-0.08, 0.08], rotation=rotation, rotation_axis="z",
                ensure_object_boundary_in_range=False, ensure_valid_placement=True,
                reference_pos=self.table_offset, z_offset=0.01, rng=self.rng,
            )
        self._build_task(arena, [self.peg, self.hole])

    def _setup_references(self):
        super()._setup_references()
        model = self.sim.model
        self.peg_body_id = model.body_name2id(self.peg.root_body)
        self.hole_body_id = model.body_name2id(self.hole.root_body)
        self.peg_tip_site_id = model.site_name2id(self.peg.naming_prefix + "tip_site")
        self.peg_center_site_id = model.site_name2id(self.peg.naming_prefix + "center_site")
        self.peg_tip_geoms = [g for g in self.peg.contact_geoms if g.endswith("tip")]

    @property
    def peg_center(self) -> np.ndarray:
        """Centre of the main box: what MAPLE calls the peg body position."""
        return np.array(self.sim.data.site_xpos[self.peg_center_site_id])

    def compute_alignment(self):
        """(cos, d, t): hole axis n (block x axis), peg axis v, d ⟂ distance, t offset along n."""
        n = np.array(self.sim.data.body_xmat[self.hole_body_id]).reshape(3, 3)[:, 0]
        v = np.array(self.sim.data.body_xmat[self.peg_body_id]).reshape(3, 3)[:, 0]
        c = np.array(self.sim.data.body_xpos[self.hole_body_id])
        p = self.peg_center
        t = float(np.dot(c - p, n))
        d = float(np.linalg.norm(np.cross(n, p - c)))
        return float(np.dot(n, v)), d, t

    def _setup_observables(self):
        observables = super()._setup_observables()
        if not self.use_object_obs:
            return observables
        data = self.sim.data

        @sensor(modality="object")
        def peg_pos(obs_cache):
            return self.peg_center

        @sensor(modality="object")
        def peg_quat(obs_cache):
            return convert_quat(np.array(data.body_xquat[self.peg_body_id]), to="xyzw")

        @sensor(modality="object")
        def robot0_gripper_to_peg(obs_cache):
            return np.array(data.site_xpos[self.peg_tip_site_id]) - self._grip_site_pos

        @sensor(modality="object")
        def hole_pos(obs_cache):
            return np.array(data.body_xpos[self.hole_body_id])

        @sensor(modality="object")
        def angle(obs_cache):
            return np.array([self.compute_alignment()[0]])

        @sensor(modality="object")
        def t(obs_cache):
            return np.array([self.compute_alignment()[2]])

        @sensor(modality="object")
        def d(obs_cache):
            return np.array([self.compute_alignment()[1]])

        return self._add_observables(observables, [peg_pos, peg_quat, robot0_gripper_to_peg, hole_pos, angle, t, d])

    def _check_success(self):
        cos, d, t = self.compute_alignment()
        return bool(d < 0.05 and abs(t) <= 0.05 and cos > 0.95)

    def staged_reward(self) -> float:
        """MAPLE's reward before scaling: reach the tip, grasp the tip, align; 1 on success."""
        if self._check_success():
            return 1.0
        if not self.reward_shaping:
            return 0.0
        tip = np.array(self.sim.data.site_xpos[self.peg_tip_site_id])
        r_reach = 0.10 * (1 - np.tanh(10.0 * np.linalg.norm(tip - self._grip_site_pos)))
        grasped = self._grasping(self.peg_tip_geoms)
        r_grasp = 0.15 * grasped
        r_align = 0.0
        if grasped:
            cos, d, t = self.compute_alignment()
            cos_r = 1 - np.tanh(3.0 * (1 - (cos + 1) / 2))
            d_r = (1 - np.tanh(15.0 * d)) * cos_r
            t_r = (1 - np.tanh(7.5 * abs(t))) * cos_r * (1 - np.tanh(15.0 * d))
            r_align = 0.15 + 0.70 * (1 * cos_r + 1 * d_r + 5 * t_r) / 7
        return max(r_reach, r_grasp, r_align)
