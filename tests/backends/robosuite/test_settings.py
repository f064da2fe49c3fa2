"""The env block's settings: what a goal file leaves out comes from the adapter, moved with its table."""
import numpy as np
import pytest

from bebop_dsl.backends.robosuite.config import parse_env


def test_a_moved_table_takes_the_default_boxes_and_heights_along():
    """nut_table_high.goal raised the table 3 cm; the reach box kept its 0.95 m top, so the
    release height the Nut run had learnt (0.947 m, 14 cm over the target) was clipped 3 cm
    lower over the raised peg, and neither the carried values nor the search got past 90 %."""
    base = parse_env({"name": "NutAssemblyRound", "horizon": 150})
    moved = parse_env({"name": "NutAssemblyRound", "horizon": 150, "table_offset": (-0.045, 0.06, 0.83)})
    shift = np.array([0.03, 0.06, 0.03])
    for box in ("bounds", "grasp_bounds", "push_bounds", "position_limits"):
        np.testing.assert_allclose(getattr(moved, box), getattr(base, box) + shift, err_msg=box)
    np.testing.assert_allclose(moved.origin, base.origin + shift)
    assert moved.lift_height == pytest.approx(base.lift_height + 0.03) and moved.carry_height == moved.lift_height


def test_what_the_env_block_sets_is_not_moved():
    env = {"name": "NutAssemblyRound", "horizon": 150, "table_offset": (-0.075, 0, 0.83),
           "bounds": ((-0.3, -0.3, 0.8), (0.15, 0.3, 0.95)), "origin": (0, 0, 0.8), "lift_height": 0.95}
    settings = parse_env(env)
    np.testing.assert_allclose(settings.bounds, env["bounds"])
    np.testing.assert_allclose(settings.grasp_bounds, env["bounds"])  # grasp and push boxes follow bounds
    np.testing.assert_allclose(settings.origin, env["origin"])
    assert settings.lift_height == 0.95
    unmoved = parse_env({"name": "NutAssemblyRound", "horizon": 150, "table_offset": (-0.075, 0, 0.8)})
    np.testing.assert_allclose(unmoved.bounds, parse_env({"name": "NutAssemblyRound", "horizon": 150}).bounds)
