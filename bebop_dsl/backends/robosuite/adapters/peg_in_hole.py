"""PegInHole: insert the peg into the hole in the block (this project's environment)."""
from bebop_dsl.backends.robosuite.adapters.base import (
    MAPLE_BOUNDS, MAPLE_GRASP_BOUNDS, MAPLE_TABLE_OFFSET, EnvAdapter, EnvDefaults, Entity, EntityRefs,
)


class PegInHoleAdapter(EnvAdapter):
    """PegInHole (envs/peg_in_hole.py): the peg has a full heading (which end points where matters)."""

    name = "PegInHole"
    list_order = 8
    defaults = EnvDefaults(
        robosuite_name="PegInHole", env_module="bebop_dsl.backends.robosuite.envs.peg_in_hole",
        controller="OSC_POSITION_YAW", origin=(-0.075, -0.15, 0.8), bounds=MAPLE_BOUNDS,
        grasp_bounds=MAPLE_GRASP_BOUNDS, push_bounds=MAPLE_GRASP_BOUNDS,
        position_limits=((-0.30, -0.30, 0.75), (0.15, 0.30, 1.00)), lift_height=0.95,
        table_offset=MAPLE_TABLE_OFFSET,
    )
    # The peg is held by its tip box, so that its main box can enter the hole (MAPLE's grasp):
    # the tip site sits 0.10 m behind the main box's centre, pos(peg) (envs/peg_in_hole.make_peg).
    # The hole's heading is its axis, the way a peg goes in.
    entities = {"peg": Entity(grasp_point=(-0.10, 0.0, 0.0)), "peg_tip": Entity(), "hole": Entity()}
    observables = {"align_cos": "peg", "align_dist": "peg"}

    def locate(self, env):
        return {"peg": EntityRefs(body=env.peg_body_id, geoms=env.peg),
                "peg_tip": EntityRefs(site=env.peg_tip_site_id),
                "hole": EntityRefs(body=env.hole_body_id)}

    def position(self, env, entity):
        """The peg's position is the centre of its main box (MAPLE's), not its body origin."""
        return env.peg_center if entity == "peg" else None

    def observe(self, env, name):
        """align_cos: cosine between the peg's and the hole's axes; align_dist: the peg centre's distance from the hole axis."""
        cos, dist, _ = env.compute_alignment()
        return cos if name == "align_cos" else dist
