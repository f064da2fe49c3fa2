"""Cleanup: drop the spam into the bin and push the jello to its spot (this project's environment)."""
from bebop_dsl.backends.robosuite.adapters.base import (
    MAPLE_BOUNDS, MAPLE_GRASP_BOUNDS, MAPLE_POSITION_LIMITS, MAPLE_TABLE_OFFSET, EnvAdapter, EnvDefaults, Entity,
    EntityRefs,
)


class CleanupAdapter(EnvAdapter):
    """Cleanup (envs/cleanup.py) with MAPLE's settings."""

    name = "Cleanup"
    list_order = 7
    defaults = EnvDefaults(
        robosuite_name="Cleanup", env_module="bebop_dsl.backends.robosuite.envs.cleanup",
        controller="OSC_POSITION_YAW", origin=MAPLE_TABLE_OFFSET, bounds=MAPLE_BOUNDS,
        grasp_bounds=MAPLE_GRASP_BOUNDS, push_bounds=MAPLE_GRASP_BOUNDS, position_limits=MAPLE_POSITION_LIMITS,
        lift_height=0.95, table_offset=MAPLE_TABLE_OFFSET,
    )
    entities = {"spam": Entity(symmetry=2), "jello": Entity(symmetry=2), "bin": Entity()}

    def locate(self, env):
        return {"spam": EntityRefs(body=env.pnp_body_ids[0], geoms=env.pnp_objs[0]),
                "jello": EntityRefs(body=env.push_body_ids[0], geoms=env.push_objs[0]),
                "bin": EntityRefs(body=env.bin_body_id)}
