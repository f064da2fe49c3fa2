"""Where a default grasp should aim, measured per object: the grasp point of each entity.

For each graspable entity of the scenes given, sweep grasp offsets on a grid (in the offset's
own frame: the object's, or the world's for a round object) with yaw 0, and count in how many
of the seeds a grasp followed by a 10 cm lift holds the object. The best offset (most holds;
ties: the least yaw, then nearest the object's origin) is the entity's grasp point (and, with
--yaws, its grasp yaw), written into its adapter or the generic adapter's table of measured
objects by hand.

    python bench/grasp_points.py --scenes NutAssemblyRound:round_nut --seeds 6
"""
from __future__ import annotations

import argparse
import itertools

import numpy as np

from bebop_dsl.backends.robosuite.backend import RobosuiteBackend


def holds(backend: RobosuiteBackend, obj: str, offset, seed: int, yaw: float = 0.0) -> bool:
    backend.reset(seed)
    grasp = backend.run_primitive("grasp", {"object": obj, "offset": np.asarray(offset, float), "yaw": yaw}, 20)
    if grasp.fault or not backend.observe("holding", obj):
        return False
    lift = backend.run_primitive("reach", {"frame": obj, "offset": np.array([0.0, 0.0, 0.1])}, 15)
    return lift.fault is None and bool(backend.observe("holding", obj))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", default="Lift:cube,PickPlaceCan:can,Stack:cubeA,NutAssemblyRound:round_nut,Cleanup:spam",
                        help="comma-separated ENV:ENTITY")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--xy", default="-0.04,-0.02,0,0.02,0.04", help="offsets tried in x and y (m)")
    parser.add_argument("--z", default="0,0.01,0.02", help="offsets tried in z (m)")
    parser.add_argument("--yaws", default="0", help="grasp yaws tried (rad, relative to the object's heading); "
                                                  "the best is the entity's grasp_yaw")
    args = parser.parse_args()
    xy = [float(v) for v in args.xy.split(",")]
    zs = [float(v) for v in args.z.split(",")]
    yaws = [float(v) for v in args.yaws.split(",")]
    print("| scene | entity | grasp point (m) | grasp yaw (rad) | holds | seeds | grid |")
    print("|---|---|---|---|---|---|---|")
    for item in args.scenes.split(","):
        scene, entity = item.split(":")
        backend = RobosuiteBackend({"name": scene}, {"o": {"binding": entity, "tags": []}})
        try:
            scores = []
            for yaw in yaws:
                for offset in itertools.product(xy, xy, zs):
                    count = sum(holds(backend, "o", offset, 100 + k, yaw) for k in range(args.seeds))
                    scores.append((count, -abs(yaw), -float(np.linalg.norm(offset)), offset, yaw))
            count, _, _, best, best_yaw = max(scores)
        finally:
            backend.close()
        print(f"| {scene} | {entity} | {tuple(round(v, 3) for v in best)} | {best_yaw:g} | {count} | {args.seeds} | "
              f"{len(xy)}x{len(xy)}x{len(zs)}x{len(yaws)} |", flush=True)


if __name__ == "__main__":
    main()
