"""numpy in and out of graspd: meshes given as arrays, grasps returned as arrays.

A mesh given as arrays is sent as an OBJ written in memory: each coordinate as Python's
``repr`` of the float64 (the shortest decimal that reads back as the same double) and graspd
reads OBJ coordinates exactly, so no digit is lost. Faces keep their order, so face indices in
a result are rows of ``faces``. (graspd matches face corners to vertices through float32
positions: two vertices that differ only below float32 precision are merged into the first.)
"""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple, Protocol, Sequence

import numpy as np

from graspd_client._stubs import graspd_pb2


class MeshArrays(NamedTuple):
    """A triangle mesh as arrays; a plain ``(vertices, faces)`` tuple works the same.

    ``vertices``: (V, 3) coordinates, float64 (any real float or integer dtype is converted
    to float64), in the caller's frame and unit. ``faces``: (F, 3) integer indices into
    ``vertices`` (0-based), one row per triangle.
    """

    vertices: Any
    faces: Any


class HasVerticesAndFaces(Protocol):
    """Any mesh object with (V, 3) ``vertices`` and (F, 3) ``faces``, e.g. trimesh.Trimesh."""

    vertices: Any
    faces: Any


def _describe(array: np.ndarray) -> str:
    return f"shape {array.shape}, dtype {array.dtype}"


def validate_mesh(vertices: Any, faces: Any) -> tuple[np.ndarray, np.ndarray]:
    """Checks a mesh given as arrays; returns (float64 (V, 3), int64 (F, 3)) copies.

    Raises ValueError (wrong shape, non-finite coordinate, index out of range, empty) or
    TypeError (a dtype that is not a real number for vertices, not an integer for faces),
    saying what was wrong and where.
    """
    v = np.asarray(vertices)
    f = np.asarray(faces)
    if v.dtype.kind not in "fiu" or (v.dtype.kind == "f" and v.dtype.itemsize > 8):
        raise TypeError(f"vertices must be a real float (float64 preferred) or integer "
                        f"array, got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (V, 3), got {_describe(v)}")
    if v.shape[0] < 3:
        raise ValueError(f"a mesh needs at least 3 vertices, got {v.shape[0]}")
    v = np.array(v, dtype=np.float64, order="C")
    finite = np.isfinite(v).all(axis=1)
    if not finite.all():
        row = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"vertices must be finite: vertex {row} is {v[row].tolist()} "
                         f"({int((~finite).sum())} non-finite vertices)")
    if f.dtype.kind not in "iu":
        hint = (" (faces.astype(np.int64) if they are whole numbers)"
                if f.dtype.kind == "f" else "")
        raise TypeError(f"faces must be an integer array, got dtype {f.dtype}{hint}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must have shape (F, 3) (triangles), got {_describe(f)}")
    if f.shape[0] == 0:
        raise ValueError("a mesh needs at least one face, got 0")
    if f.dtype.kind == "u" and f.dtype.itemsize >= 8 and int(f.max()) > np.iinfo(np.int64).max:
        raise ValueError(f"faces index beyond the {v.shape[0]} vertices: {int(f.max())}")
    f = np.array(f, dtype=np.int64, order="C")
    bad = ((f < 0) | (f >= v.shape[0])).any(axis=1)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise ValueError(f"faces must index the {v.shape[0]} vertices (0-based): face {row} is "
                         f"{f[row].tolist()} ({int(bad.sum())} faces out of range)")
    return v, f


def encode_obj(vertices: Any, faces: Any) -> bytes:
    """The OBJ bytes graspd_client uploads for a mesh given as arrays (validated first, see
    validate_mesh): ``v`` records with every coordinate at full double precision, then
    1-based ``f`` records in the order of ``faces``. The same arrays give the same bytes,
    hence the same mesh id."""
    v, f = validate_mesh(vertices, faces)
    lines = [f"# graspd_client: {len(v)} vertices, {len(f)} faces\n"]
    lines += [f"v {x!r} {y!r} {z!r}\n" for x, y, z in v.tolist()]
    lines += [f"f {a} {b} {c}\n" for a, b, c in (f + 1).tolist()]
    return "".join(lines).encode("ascii")


def as_mesh_arrays(mesh: Any) -> MeshArrays | None:
    """``mesh`` as MeshArrays when it is given as arrays: a (vertices, faces) tuple, or an
    object with ``vertices`` and ``faces`` attributes (trimesh.Trimesh, for one); else None."""
    if isinstance(mesh, tuple):
        if len(mesh) != 2:
            raise ValueError(f"a mesh given as a tuple must be (vertices, faces), got a tuple "
                             f"of {len(mesh)}")
        return MeshArrays(*mesh)
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return MeshArrays(mesh.vertices, mesh.faces)
    return None


def points_array(values: Any, what: str) -> np.ndarray:
    """(m, 3) finite float64 points or vectors, e.g. evaluate_points' positions."""
    array = np.asarray(values)
    if array.dtype.kind not in "fiu":
        raise TypeError(f"{what} must be real numbers, got dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{what} must have shape (m, 3), got {_describe(array)}")
    array = array.astype(np.float64)
    if not np.isfinite(array).all():
        raise ValueError(f"{what} must be finite, got {array.tolist()}")
    return array


def face_indices(values: Sequence[int] | np.ndarray, what: str) -> list[int]:
    """Face indices as a list of ints; numpy integer arrays are fine, floats are refused."""
    array = np.asarray(values)
    if array.size == 0:
        return []
    if array.dtype.kind not in "iu" or array.ndim != 1:
        raise TypeError(f"{what} must be a 1-D sequence of integers, got {_describe(array)}")
    return [int(value) for value in array]


def _vec3s(values) -> np.ndarray:
    array = np.array([(p.x, p.y, p.z) for p in values], dtype=np.float64).reshape(-1, 3)
    array.setflags(write=False)
    return array


@dataclasses.dataclass(frozen=True)
class GraspArrays:
    """A graspd_pb2.Grasp with its contacts as numpy arrays (read-only), m contacts.

    Frames as in the proto: ``contacts_normalized`` in the normalised frame (the mesh fits the
    unit ball), ``contacts_original`` in the mesh's own frame and unit (shape (0, 3) when the
    contacts were given as points), ``normals`` inward unit normals (the same in both frames).
    q, reachability (R) and theta are in the normalised frame.
    """

    faces: np.ndarray  # (m,) int64: one face per contact on `level` (empty for points)
    contacts_normalized: np.ndarray  # (m, 3) float64
    contacts_original: np.ndarray  # (m, 3) float64, or (0, 3)
    normals: np.ndarray  # (m, 3) float64
    q: float
    reachability: float
    theta: float
    force_closed: bool
    reachable: bool
    level: int

    @classmethod
    def from_proto(cls, grasp: graspd_pb2.Grasp) -> GraspArrays:
        """The arrays of a Grasp message (e.g. PlanResult.best, LevelUpdate.grasp)."""
        faces = np.array(grasp.faces, dtype=np.int64)
        faces.setflags(write=False)
        return cls(faces=faces, contacts_normalized=_vec3s(grasp.contacts_normalized),
                   contacts_original=_vec3s(grasp.contacts_original),
                   normals=_vec3s(grasp.normals), q=grasp.q, reachability=grasp.reachability,
                   theta=grasp.theta, force_closed=grasp.force_closed,
                   reachable=grasp.reachable, level=grasp.level)


def grasp_arrays(grasp: graspd_pb2.Grasp) -> GraspArrays:
    """GraspArrays.from_proto: e.g. ``grasp_arrays(client.evaluate(...)).contacts_original``."""
    return GraspArrays.from_proto(grasp)
