#!/usr/bin/env python3
"""Plans a grasp on a mesh held as numpy arrays and prints the contacts as arrays.

    plan_arrays.py [--server HOST:PORT] [MESH.obj] [--r R] [--seed S] [--restarts N]

Without MESH it plans on an ellipsoid made here (a UV sphere of 40 x 20 quads, scaled to
semi-axes 0.10, 0.06, 0.04 m and centred at (0.5, 0, 0.2) m, as a depth camera or trimesh
would hand it over); with MESH (a triangle OBJ) it reads the file's `v` and `f` records into
arrays first. The arrays are sent as they are (vertices (V, 3) float64, faces (F, 3) int64);
the grasp's contacts come back in the arrays' frame and unit (contacts_original) and in the
normalised frame (the mesh fits the unit ball), with inward unit normals, and the example
checks that each original contact is the midpoint of its face.
"""

import argparse
import os
import sys

import numpy as np

from graspd_client import GraspdClient, GraspdError


def ellipsoid(stacks=20, slices=40):
    """Vertices and triangles of a closed UV ellipsoid, outward-facing (counter-clockwise)."""
    theta = np.linspace(0, np.pi, stacks + 1)[1:-1]  # polar angle of the rings
    phi = np.linspace(0, 2 * np.pi, slices, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    unit = np.vstack([[0, 0, 1], ring.reshape(-1, 3), [0, 0, -1]])
    vertices = unit * [0.10, 0.06, 0.04] + [0.5, 0.0, 0.2]
    top, bottom = 0, len(unit) - 1

    def ring_vertex(i, j):
        return 1 + i * slices + j % slices

    faces = [[top, ring_vertex(0, j), ring_vertex(0, j + 1)] for j in range(slices)]
    for i in range(stacks - 2):
        for j in range(slices):
            a, b = ring_vertex(i, j), ring_vertex(i, j + 1)
            c, d = ring_vertex(i + 1, j), ring_vertex(i + 1, j + 1)
            faces += [[a, c, d], [a, d, b]]
    faces += [[bottom, ring_vertex(stacks - 2, j + 1), ring_vertex(stacks - 2, j)]
              for j in range(slices)]
    return vertices, np.array(faces, dtype=np.int64)


def read_obj(path):
    """(vertices, faces) of a triangle OBJ file's v and f records (f a/t/n ... is fine)."""
    vertices, faces = [], []
    with open(path, encoding="utf-8") as file:
        for line in file:
            fields = line.split()
            if fields[:1] == ["v"]:
                vertices.append([float(x) for x in fields[1:4]])
            elif fields[:1] == ["f"]:
                if len(fields) != 4:
                    sys.exit(f"plan_arrays.py: {path}: only triangles, got: {line.strip()}")
                faces.append([int(corner.split("/")[0]) - 1 for corner in fields[1:]])
    return np.array(vertices, dtype=np.float64), np.array(faces, dtype=np.int64)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default=os.environ.get("GRASPD_SERVER", "127.0.0.1:50051"),
                        help="graspd address (default: $GRASPD_SERVER or 127.0.0.1:50051)")
    parser.add_argument("mesh", metavar="MESH", nargs="?",
                        help="a triangle OBJ to read into arrays (default: an ellipsoid)")
    parser.add_argument("--r", type=float, default=0.5,
                        help="reachability bound, normalised units (default 0.5)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--restarts", type=int, default=1, help="random starts (default 1)")
    args = parser.parse_args()

    vertices, faces = read_obj(args.mesh) if args.mesh else ellipsoid()
    print(f"mesh: vertices {vertices.shape} {vertices.dtype}, faces {faces.shape} {faces.dtype}")
    try:
        with GraspdClient(args.server, timeout=300) as client:
            outcome = client.plan((vertices, faces), parameters={"reach_bound": args.r},
                                  seed=args.seed, restarts=args.restarts)
    except GraspdError as error:
        sys.exit(f"plan_arrays.py: {error.code}: {error.message}")
    except (ValueError, TypeError, OSError) as error:  # arrays the client refuses, files
        sys.exit(f"plan_arrays.py: {error}")

    best = outcome.best
    print(f"mesh id {outcome.result.mesh_id} ({'uploaded' if outcome.uploaded else 'cached'})")
    print(f"best grasp: faces {best.faces.tolist()}  Q {best.q:.6f}  R {best.reachability:.4f}  "
          f"{'reachable' if best.reachable else 'unreachable'}  "
          f"{'force-closed' if best.force_closed else 'not force-closed'}")
    with np.printoptions(precision=6, suppress=True):
        print(f"contacts (mesh frame and unit):\n{best.contacts_original}")
        print(f"contacts (normalised frame):\n{best.contacts_normalized}")
        print(f"inward normals:\n{best.normals}")
    midpoints = vertices[faces[best.faces]].mean(axis=1)
    error = float(np.abs(best.contacts_original - midpoints).max())
    print(f"largest distance of a contact from its face's midpoint: {error:.3g}")
    if error > 1e-9 * max(1.0, float(np.abs(vertices).max())):
        sys.exit("plan_arrays.py: the contacts are not the faces' midpoints")


if __name__ == "__main__":
    main()
