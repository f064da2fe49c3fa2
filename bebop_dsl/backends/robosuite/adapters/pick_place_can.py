"""PickPlaceCan: put the can into its spot in bin 2 (robosuite's PickPlaceCan, MAPLE's target spot)."""
import numpy as np

from bebop_dsl.backends.robosuite.adapters.base import EnvAdapter, EnvDefaults, Entity, EntityRefs


class PickPlaceCanAdapter(EnvAdapter):
    """MaplePickPlaceCan (envs/maple_pick_place.py) with MAPLE's bins and settings."""

    name = "PickPlaceCan"
    list_order = 3
    defaults = EnvDefaults(
        robosuite_name="MaplePickPlaceCan", env_module="bebop_dsl.backends.robosuite.envs.maple_pick_place",
        controller="OSC_POSITION_YAW", origin=(-0.075, 0.0, 0.8),
        bounds=((-0.15, -0.50, 0.82), (0.15, 0.50, 1.02)), grasp_bounds=((-0.15, -0.50, 0.82), (0.15, 0.50, 0.88)),
        push_bounds=((-0.15, -0.50, 0.82), (0.15, 0.50, 0.88)),
        position_limits=((-0.15, -0.50, 0.75), (0.15, 0.50, 1.15)), lift_height=1.0,
        make_kwargs={"bin1_pos": (0.0, -0.25, 0.8), "bin2_pos": (0.0, 0.28, 0.8)},
    )
    entities = {"can": Entity(symmetry=0)}

    def fix_scene(self, env):
        """Move the bin bodies to bin1_pos/bin2_pos: robosuite 1.5 uses those for its logic but leaves the bodies at x = 0.1."""
        model = env.sim.model
        for body, pos in (("bin1", env.bin1_pos), ("bin2", env.bin2_pos)):
            model.body_pos[model.body_name2id(body)] = np.asarray(pos, float)
        env.sim.forward()

    def locate(self, env):
        can = env.objects[env.object_id]
        return {"can": EntityRefs(body=env.obj_body_id[can.name], geoms=can)}
