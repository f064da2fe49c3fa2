"""Building the robosuite environment and reading entity state from it.

`make_env` creates the one environment a backend owns, with MAPLE's settings and this
project's absolute world-frame arm controller (see controller.py). `Entities` maps the
backend's entity names (`cube`, `handle`, `centroid`, ...) to positions, yaws, grasp geoms
and joint angles in the live simulation.
"""
from __future__ import annotations

import numpy as np

from bebop_dsl.backends.robosuite.config import BackendSettings


MODEL_SEED = 0


def _register_maple_gripper():
    """A Panda gripper that moves as fast per control step as MAPLE's did.

    robosuite's PandaGripper integrates sign(command) into its finger target by `speed` each
    time `format_action` runs. robosuite <= 1.4 (MAPLE's fork) ran it on every simulation
    substep: 0.01 x 50 substeps at 10 Hz = 0.5 per control step, so 3-4 steps open or close
    the hand. robosuite 1.5 runs it once per control step with speed 0.2: 10 steps from open
    to closed, which made MAPLE's step counts (grasp 2+3, open 4) too short. This subclass
    restores 0.5 per control step; geometry, actuators and names are PandaGripper's.
    """
    from robosuite.models.grippers import GRIPPER_MAPPING, register_gripper
    from robosuite.models.grippers.panda_gripper import PandaGripper

    if "MaplePandaGripper" in GRIPPER_MAPPING:
        return

    class MaplePandaGripper(PandaGripper):
        @property
        def speed(self):
            return MAPLE_GRIPPER_SPEED

    register_gripper(MaplePandaGripper)


MAPLE_GRIPPER_SPEED = 0.5


def arm_controller_config():
    """The composite controller config: BASIC with an OSC_POSE arm taking absolute world targets.

    MAPLE's skills hand the OSC an absolute world goal (`set_pos`/`set_ori`) every step. robosuite
    1.5 has no such override, but its OSC part controller takes `input_type="absolute"` with
    `input_ref_frame="world"`, which interprets the action as exactly that goal (position and
    axis-angle orientation). kp 150, critically damped, decoupled position/orientation: MAPLE's.
    """
    from robosuite.controllers import load_composite_controller_config

    cfg = load_composite_controller_config(controller="BASIC", robot="Panda")
    arm = cfg["body_parts"]["right"]
    arm.update(
        type="OSC_POSE", input_type="absolute", input_ref_frame="world", kp=150,
        damping_ratio=1, uncouple_pos_ori=True, position_limits=None, orientation_limits=None,
        interpolation=None,
    )
    # Only the arm exists on a fixed-base Panda; dropping the other parts silences warnings.
    cfg["body_parts"] = {"right": arm}
    return cfg


def make_env(settings: BackendSettings, offscreen: bool = False):
    """Create the robosuite env for `settings` (MAPLE §0 settings, no renderer, soft resets)."""
    import robosuite as suite

    from bebop_dsl.backends.robosuite import envs as _own_envs  # noqa: F401  registers Cleanup, PegInHole

    d = settings.defaults
    kwargs = dict(
        robots="Panda", controller_configs=arm_controller_config(), has_renderer=False,
        has_offscreen_renderer=offscreen, use_camera_obs=False, use_object_obs=True,
        hard_reset=False, reward_shaping=True, ignore_done=True, control_freq=settings.control_freq,
        horizon=settings.horizon, reward_scale=settings.reward_scale,
        # The model is built once (soft resets), and building it draws from env.rng too (Lift's
        # cube size, Wipe's table friction): a fixed construction seed makes the scene the
        # same in every process. reset(seed) re-seeds the same generator per episode.
        seed=MODEL_SEED,
    )
    kwargs.update(d.extra_kwargs)
    if settings.name != "Wipe":  # Wipe's robot carries robosuite's WipingGripper (no fingers)
        _register_maple_gripper()
        kwargs["gripper_types"] = "MaplePandaGripper"
    if settings.name == "Wipe":
        from robosuite.environments.manipulation.wipe import DEFAULT_WIPE_CONFIG

        # MAPLE's Wipe task values where upstream's config has the same knob (MAPLE-ENVS §5).
        task_config = dict(DEFAULT_WIPE_CONFIG)
        task_config.update(
            table_offset=list(settings.table_offset), wipe_contact_reward=0.05,
            distance_multiplier=0.05, excess_force_penalty_mul=0.01, num_markers=150,
            early_terminations=False,
        )
        kwargs["task_config"] = task_config
    elif settings.table_offset is not None:
        kwargs["table_offset"] = tuple(settings.table_offset)
    env = suite.make(d.robosuite_name, **kwargs)
    if settings.name == "PickPlaceCan":
        _move_bins(env)
    if settings.name == "NutAssemblyRound":
        _move_pegs(env, settings.table_offset)
    return env


# Pegs relative to the table top centre. robosuite 1.5 fixes them in world coordinates
# (x = 0.23) whatever the table offset; the paper's goal `nut at none (0.125, -0.1, 0)` (origin
# = MAPLE's table at x = -0.075) puts the round peg 0.125 m in front of the table centre, so
# the pegs are moved there, with the table, as in the paper's scene.
MAPLE_PEG_OFFSETS = {"peg1": (0.125, 0.1, 0.05), "peg2": (0.125, -0.1, 0.05)}


def _move_pegs(env, table_offset):
    model = env.sim.model
    for body, offset in MAPLE_PEG_OFFSETS.items():
        model.body_pos[model.body_name2id(body)] = np.asarray(table_offset, float) + offset
    env.sim.forward()


def _move_bins(env):
    """Put the two bins where the env's logic thinks they are.

    robosuite 1.5's PickPlace accepts bin1_pos/bin2_pos and uses them for sampling, rewards and
    the success test, but BinsArena leaves the bin bodies at their xml positions (x = 0.1).
    MAPLE's bins are at x = 0, so the compiled model's bin bodies are moved to match (the
    model is built once; soft resets keep the change).
    """
    model = env.sim.model
    for body, pos in (("bin1", env.bin1_pos), ("bin2", env.bin2_pos)):
        model.body_pos[model.body_name2id(body)] = np.asarray(pos, float)
    env.sim.forward()


# Rotational symmetry order about the vertical axis (0: round, no heading). Entities not
# listed have none (order 1): door, handle, peg (tip vs. body), peg_tip, hole, bin.
# The round nut counts as round: its ring (an octagon of walls) can be pinched anywhere, so
# grasp offsets and headings for it are in the world frame, as in MAPLE. In its own frame (to
# grasp the handle, which points in a random direction) the wrist would have to turn up to a
# quarter turn, and that missed the grasp's 20-step limit in half the episodes.
YAW_SYMMETRY = {"cube": 4, "cubeA": 4, "cubeB": 4, "can": 0, "spam": 2, "jello": 2, "centroid": 0,
                "round_peg": 0, "round_nut": 0}


def _yaw_of_matrix(mat: np.ndarray) -> float:
    """Heading of a body: the angle of its x axis projected on the world xy plane."""
    return float(np.arctan2(mat[1, 0], mat[0, 0]))


class Entities:
    """Reads the state of one env's named entities from the live simulation."""

    def __init__(self, env, settings: BackendSettings):
        self.env = env
        self.settings = settings
        self.names = settings.defaults.entities
        self.refresh_ids()

    def refresh_ids(self):
        """Look up body/site ids (they are fixed for the env's lifetime with soft resets)."""
        env = self.env
        name = self.settings.name
        self._bodies: dict[str, int] = {}
        self._sites: dict[str, int] = {}
        self._geoms: dict[str, list] = {}
        if name == "Lift":
            self._bodies["cube"] = env.cube_body_id
            self._geoms["cube"] = env.cube
        elif name == "Door":
            self._bodies["door"] = env.object_body_ids["door"]
            self._sites["handle"] = env.door_handle_site_id
            self._geoms["handle"] = [g for g in env.door.contact_geoms if g.endswith(("handle", "handle_base"))]
            self._geoms["door"] = env.door
        elif name == "PickPlaceCan":
            can = env.objects[env.object_id]
            self._bodies["can"] = env.obj_body_id[can.name]
            self._geoms["can"] = can
        elif name == "Stack":
            self._bodies["cubeA"], self._geoms["cubeA"] = env.cubeA_body_id, env.cubeA
            self._bodies["cubeB"], self._geoms["cubeB"] = env.cubeB_body_id, env.cubeB
        elif name == "NutAssemblyRound":
            nut = env.nuts[env.nut_id]
            self._bodies["round_nut"] = env.obj_body_id[nut.name]
            self._geoms["round_nut"] = nut
            self._bodies["round_peg"] = env.peg2_body_id
        elif name == "Cleanup":
            self._bodies["spam"], self._geoms["spam"] = env.pnp_body_ids[0], env.pnp_objs[0]
            self._bodies["jello"], self._geoms["jello"] = env.push_body_ids[0], env.push_objs[0]
            self._bodies["bin"] = env.bin_body_id
        elif name == "PegInHole":
            self._bodies["peg"], self._geoms["peg"] = env.peg_body_id, env.peg
            self._sites["peg_tip"] = env.peg_tip_site_id  # where MAPLE affords the grasp
            self._bodies["hole"] = env.hole_body_id

    def pos(self, entity: str) -> np.ndarray:
        data = self.env.sim.data
        if entity == "centroid":
            # Mean of the markers not yet wiped (table_offset once everything is wiped, as MAPLE).
            _, centroid, _ = self.env._get_wipe_information()
            if len(self.env.wiped_markers) >= len(self.env.model.mujoco_arena.markers):
                return np.asarray(self.settings.table_offset, float).copy()
            return np.asarray(centroid, float).copy()
        if entity == "peg":  # MAPLE's peg position is the centre of the main box
            return self.env.peg_center
        if entity in self._sites:
            return np.array(data.site_xpos[self._sites[entity]])
        return np.array(data.body_xpos[self._bodies[entity]])

    def yaw(self, entity: str) -> float:
        """Heading of the entity, modulo its rotational symmetry about z (YAW_SYMMETRY).

        A cube looks the same every quarter turn, so its heading is reported in [-pi/4, pi/4):
        a grasp yaw relative to it then means the same physical grasp whatever the sampled
        orientation. A can has no heading (0).
        """
        order = YAW_SYMMETRY.get(entity, 1)
        if order == 0 or entity not in self._bodies:
            return 0.0
        heading = _yaw_of_matrix(np.asarray(self.env.sim.data.body_xmat[self._bodies[entity]]).reshape(3, 3))
        period = 2 * np.pi / order
        return float((heading + period / 2) % period - period / 2)

    def yaw_period(self, entity: str) -> float | None:
        """Rotation after which the entity looks the same (None: round, any heading will do)."""
        order = YAW_SYMMETRY.get(entity, 1)
        return None if order == 0 else 2 * np.pi / order

    def graspable(self, entity: str) -> bool:
        return entity in self._geoms

    def holding(self, entity: str) -> bool:
        """Both finger pads touch the entity (robosuite's `_check_grasp`)."""
        if entity not in self._geoms:
            return False
        return bool(self.env._check_grasp(gripper=self.env.robots[0].gripper["right"],
                                          object_geoms=self._geoms[entity]))

    def angle(self, entity: str) -> float:
        env = self.env
        if entity == "door":
            return float(env.sim.data.qpos[env.hinge_qpos_addr])
        if entity == "handle":
            return float(env.sim.data.qpos[env.handle_qpos_addr])
        raise KeyError(entity)

    def alignment(self) -> tuple[float, float, float]:
        """PegInHole's (cos, d, t): MAPLE-ENVS §2 `_compute_orientation`."""
        return self.env.compute_alignment()
