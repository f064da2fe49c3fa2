"""PickPlaceCan with MAPLE's target spot for the can.

robosuite's PickPlace gives each of its four objects a quadrant of bin 2; the can is object 3,
so upstream 1.5's PickPlaceCan only counts the can as placed in bin 2's +x/+y quadrant. MAPLE's
single-object PickPlaceCan builds the can alone, as object 0, so its target is the first
quadrant (−x/−y of bin 2's centre): with MAPLE's bin 2 at (0, 0.28, 0.8) that spot's centre is
(−0.0975, 0.1575), which is where the paper's goal `can at none (0, 0.15, 0)` points (origin
(−0.075, 0, 0.8)). This env keeps everything of upstream's but that choice of quadrant, for
the success test and for the staged reward's hover term alike.
"""
from __future__ import annotations

from robosuite.environments.manipulation.pick_place import PickPlaceCan

MAPLE_TARGET_QUADRANT = 0


class MaplePickPlaceCan(PickPlaceCan):
    """robosuite's PickPlaceCan judging the can against bin 2's first quadrant, as MAPLE's scene does."""

    def _setup_references(self):
        super()._setup_references()  # computes target_bin_placements
        # every object (only the can is live) is judged against the first quadrant's centre
        self.target_bin_placements[:] = self.target_bin_placements[MAPLE_TARGET_QUADRANT]

    def not_in_bin(self, obj_pos, bin_id):
        """Whether `obj_pos` is outside the target quadrant (whichever quadrant `bin_id` names)."""
        return super().not_in_bin(obj_pos, MAPLE_TARGET_QUADRANT)
