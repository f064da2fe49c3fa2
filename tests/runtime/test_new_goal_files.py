"""The goal files for other arms and scenes without an adapter compile and play an episode at
the domain's defaults (one episode each, seed 1337)."""
import pytest

from bebop_dsl.compiler import compile_files
from bebop_dsl.runtime.policy import Policy
from tests.support.paths import ROOT

pytestmark = pytest.mark.sim

# goal file -> whether the defaults succeed on seed 1337 (bebop run, docs/backend.md), None: not asserted
GOALS = {
    "lift_ur5e": True, "lift_iiwa": True, "lift_kinova3": True, "lift_sawyer": True,
    "pnp_milk": True, "pnp_bread": True, "pnp_cereal": True, "nut_square": None, "pnp_four": None,
}


@pytest.mark.parametrize("name", list(GOALS))
def test_the_goal_file_compiles_and_plays_an_episode(name):
    tree = compile_files(str(ROOT / "domains/robosuite.bdl"), str(ROOT / f"tasks/{name}.goal"))
    policy = Policy(tree)
    try:
        result = policy.run_episode(1337)
    finally:
        policy.close()
    assert result.fault is None and result.steps > 0 and result.calls
    if GOALS[name] is not None:
        assert result.success is GOALS[name], (result.status, result.steps, result.calls)
