#!/usr/bin/env python3
"""Uploads a mesh to graspd, plans a grasp and prints every level as it is refined.

    plan_grasp.py [--server HOST:PORT] MESH [--r R] [--seed S] [--restarts N]

Q, R, r and theta are in the mesh's normalised frame (the mesh fits the unit ball).
"""

import argparse
import os
import sys

from graspd_client import GraspdClient, GraspdError


def grasp_summary(grasp):
    closed = "force-closed" if grasp.force_closed else "not force-closed"
    return (f"Q {grasp.q:.6f}  R {grasp.reachability:.4f}  theta {grasp.theta:+.6f}  "
            f"{closed}")


def print_level(update):
    faces = " ".join(str(face) for face in update.grasp.faces)
    print(f"run {update.run} level {update.level}/{update.num_levels - 1}  "
          f"faces {update.level_faces:7d}  grasp [{faces}]  {grasp_summary(update.grasp)}",
          flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default=os.environ.get("GRASPD_SERVER", "127.0.0.1:50051"),
                        help="graspd address (default: $GRASPD_SERVER or 127.0.0.1:50051)")
    parser.add_argument("mesh", metavar="MESH", help="mesh file (OBJ, PLY, STL, OFF, glTF, GLB)")
    parser.add_argument("--r", type=float, help="reachability bound, normalised units")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--restarts", type=int, default=1, help="random starts (default 1)")
    args = parser.parse_args()

    parameters = {} if args.r is None else {"reach_bound": args.r}
    try:
        with GraspdClient(args.server, timeout=300) as client:
            upload = client.upload_file(args.mesh)
            print(f"mesh {args.mesh}: id {upload.mesh_id}, {upload.stats.faces} faces, "
                  f"{upload.stats.vertices} vertices"
                  f"{' (already on the server)' if upload.already_present else ''}", flush=True)
            outcome = client.plan(upload.mesh_id, parameters=parameters, restarts=args.restarts,
                                  seed=args.seed, on_level=print_level)
    except GraspdError as error:
        sys.exit(f"plan_grasp.py: {error.code}: {error.message}")
    except OSError as error:
        sys.exit(f"plan_grasp.py: {error}")

    result = outcome.result
    faces = " ".join(str(face) for face in result.best.faces)
    print(f"best run {result.best_run}: faces {faces}  {grasp_summary(result.best)}  "
          f"(build {result.build_seconds:.3f} s, solve {result.solve_seconds:.3f} s)")
    for point, normal in zip(result.best.contacts_original, result.best.normals):
        print(f"  contact ({point.x:.6g}, {point.y:.6g}, {point.z:.6g}) file units, "
              f"inward normal ({normal.x:.4f}, {normal.y:.4f}, {normal.z:.4f})")


if __name__ == "__main__":
    main()
