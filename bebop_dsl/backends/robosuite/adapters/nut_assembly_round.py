"""NutAssemblyRound: put the round nut on its peg (robosuite's own environment, MAPLE's peg positions)."""
import numpy as np

from bebop_dsl.backends.robosuite.adapters.base import (
    MAPLE_BOUNDS, MAPLE_GRASP_BOUNDS, MAPLE_POSITION_LIMITS, MAPLE_TABLE_OFFSET, EnvAdapter, EnvDefaults, Entity,
    EntityRefs,
)

# Pegs relative to the table top centre, where MAPLE's scene has them (docs/backend-notes.md).
PEG_OFFSETS = {"peg1": (0.125, 0.1, 0.05), "peg2": (0.125, -0.1, 0.05)}


class NutAssemblyRoundAdapter(EnvAdapter):
    """robosuite's NutAssemblyRound on MAPLE's table; the nut counts as round (its ring can be pinched anywhere)."""

    name = "NutAssemblyRound"
    list_order = 6
    defaults = EnvDefaults(
        robosuite_name="NutAssemblyRound", controller="OSC_POSITION_YAW", origin=MAPLE_TABLE_OFFSET,
        bounds=MAPLE_BOUNDS, grasp_bounds=MAPLE_GRASP_BOUNDS, push_bounds=MAPLE_GRASP_BOUNDS,
        position_limits=MAPLE_POSITION_LIMITS, lift_height=0.95, table_offset=MAPLE_TABLE_OFFSET,
    )
    # grasp point: the ring, 3 cm from the nut body's origin (bench/grasp_points.py)
    entities = {"round_nut": Entity(symmetry=0, grasp_point=(0.0, 0.03, 0.0)), "round_peg": Entity(symmetry=0)}

    def fix_scene(self, env):
        """Move the pegs with the table: robosuite 1.5 fixes them in world coordinates whatever the table offset."""
        model = env.sim.model
        for body, offset in PEG_OFFSETS.items():
            model.body_pos[model.body_name2id(body)] = np.asarray(self.settings.table_offset, float) + offset
        env.sim.forward()

    def locate(self, env):
        nut = env.nuts[env.nut_id]
        return {"round_nut": EntityRefs(body=env.obj_body_id[nut.name], geoms=nut),
                "round_peg": EntityRefs(body=env.peg2_body_id)}
