"""Lift: pick up the cube (robosuite's own environment)."""
from bebop_dsl.backends.robosuite.adapters.base import (
    MAPLE_BOUNDS, MAPLE_GRASP_BOUNDS, MAPLE_POSITION_LIMITS, EnvAdapter, EnvDefaults, Entity, EntityRefs,
    on_fixed_table,
)


class LiftAdapter(EnvAdapter):
    """robosuite's Lift with MAPLE's settings."""

    name = "Lift"
    list_order = 1
    defaults = EnvDefaults(
        robosuite_name="Lift", controller="OSC_POSITION_YAW", origin=(0.0, 0.0, 0.8),
        bounds=on_fixed_table(MAPLE_BOUNDS), grasp_bounds=on_fixed_table(MAPLE_GRASP_BOUNDS),
        push_bounds=on_fixed_table(MAPLE_GRASP_BOUNDS), position_limits=on_fixed_table(MAPLE_POSITION_LIMITS),
        lift_height=0.95,
    )
    entities = {"cube": Entity(symmetry=4)}

    def locate(self, env):
        return {"cube": EntityRefs(body=env.cube_body_id, geoms=env.cube)}
