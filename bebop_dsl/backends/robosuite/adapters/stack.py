"""Stack: put the red cube on the green one (robosuite's Stack, MAPLE's reward)."""
from bebop_dsl.backends.robosuite.adapters.base import (
    MAPLE_BOUNDS, MAPLE_GRASP_BOUNDS, MAPLE_POSITION_LIMITS, EnvAdapter, EnvDefaults, Entity, EntityRefs,
    on_fixed_table,
)


class StackAdapter(EnvAdapter):
    """MapleStack (envs/maple_stack.py): cubeA is the red cube, cubeB the green one."""

    name = "Stack"
    list_order = 5
    defaults = EnvDefaults(
        robosuite_name="MapleStack", env_module="bebop_dsl.backends.robosuite.envs.maple_stack",
        controller="OSC_POSITION_YAW", origin=(0.0, 0.0, 0.8),
        bounds=on_fixed_table(MAPLE_BOUNDS), grasp_bounds=on_fixed_table(MAPLE_GRASP_BOUNDS),
        push_bounds=on_fixed_table(MAPLE_GRASP_BOUNDS), position_limits=on_fixed_table(MAPLE_POSITION_LIMITS),
        lift_height=0.95,
    )
    entities = {"cubeA": Entity(symmetry=4), "cubeB": Entity(symmetry=4)}

    def locate(self, env):
        return {"cubeA": EntityRefs(body=env.cubeA_body_id, geoms=env.cubeA),
                "cubeB": EntityRefs(body=env.cubeB_body_id, geoms=env.cubeB)}
