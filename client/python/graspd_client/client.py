"""Blocking client of graspd.v1.GraspPlanner (proto/graspd/v1/graspd.proto).

Frames and units are the proto's: Q, R, r, theta, contacts_normalized and the
centre of mass are in the mesh's normalised frame (the mesh fits the unit
ball); *_original fields are in the uploaded file's frame and unit.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import re
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence, Union

import grpc
import numpy as np

from graspd_client._stubs import graspd_pb2, graspd_pb2_grpc, health_pb2, health_pb2_grpc
from graspd_client.arrays import (GraspArrays, HasVerticesAndFaces, MeshArrays,
                                  as_mesh_arrays, encode_obj, face_indices, points_array)
from graspd_client.errors import GraspdError

CHUNK_BYTES = 64 * 1024
_MAX_RECEIVE_BYTES = 64 * 1024 * 1024
_MESH_ID = re.compile(r"[0-9a-f]{64}")

# What plan and evaluate take as a mesh: a file path, the file's bytes, a mesh id (a str of 64
# lower-case hex digits that names no file), or arrays: MeshArrays, a (vertices, faces) tuple
# or an object with vertices and faces attributes (see graspd_client.arrays).
Mesh = Union[str, os.PathLike, bytes, bytearray, memoryview, MeshArrays, tuple[Any, Any],
             HasVerticesAndFaces]
# 3-D points or vectors: an (m, 3) array or a sequence of (x, y, z).
Points = Union[np.ndarray, Sequence[Sequence[float]]]


@dataclasses.dataclass(frozen=True)
class UploadResult:
    """What UploadMesh returned."""

    mesh_id: str  # lower-case hex SHA-256 of the file's bytes
    stats: graspd_pb2.MeshStats
    already_present: bool  # the server already held these bytes


@dataclasses.dataclass(frozen=True)
class PlanOutcome:
    """What a Plan stream carried, and whether the client had to upload."""

    result: graspd_pb2.PlanResult
    updates: list[graspd_pb2.LevelUpdate]  # every LevelUpdate, in arrival order
    uploaded: bool  # the server did not know the mesh, so it was uploaded
    # Budget planning: every graspd_pb2.BestUpdate, in arrival order (each strictly better
    # than the one before; the last is result.best). Empty without a budget.
    best_updates: list[graspd_pb2.BestUpdate] = dataclasses.field(default_factory=list)
    # Certification (plan's ``certify``): every graspd_pb2.BoundUpdate, in arrival order
    # (upper bounds never increase; the last is result.optimality's). Empty without it.
    bound_updates: list[graspd_pb2.BoundUpdate] = dataclasses.field(default_factory=list)

    @property
    def optimality(self) -> graspd_pb2.Optimality | None:
        """``result.optimality`` (upper_bound, gap, exact, nodes, evaluations, seconds,
        from_certificate) when the plan was certified, else None."""
        return self.result.optimality if self.result.HasField("optimality") else None

    @property
    def best(self) -> GraspArrays:
        """``result.best`` (the best grasp on the input mesh) with numpy arrays: faces,
        contacts in both frames, normals."""
        return GraspArrays.from_proto(self.result.best)


def _enum(enum_type, prefix: str, value: str | int | None, what: str,
          aliases: Mapping[str, str] | None = None, unlisted: Sequence[str] = ()) -> int:
    """Maps None, a short name such as "kmeans", a full name such as "INIT_METHOD_KMEANS"
    (both case-insensitive) or a number to an enum value.

    ``aliases`` maps extra short names to value names without the prefix, e.g. {"coarse":
    "COARSE_BEST"}; the error message lists an alias instead of the name it stands for, and
    leaves out the ``unlisted`` names (values the server only sends).
    An unknown name raises ValueError naming ``what`` and the short names; a number is sent
    as it is (the server answers INVALID_ARGUMENT for one outside the enum).
    """
    aliases = aliases or {}
    if value is None:
        return 0
    if isinstance(value, str):
        name = aliases.get(value.lower(), value).upper()
        if not name.startswith(prefix):
            name = prefix + name
        if name in enum_type.keys():
            return enum_type.Value(name)
        shown = {target: alias for alias, target in aliases.items()}
        short_names = ", ".join(shown.get(key[len(prefix):], key[len(prefix):].lower())
                                for key in enum_type.keys()
                                if key[len(prefix):] not in ("UNSPECIFIED", *unlisted))
        raise ValueError(f"{what} {value!r} is not one of {short_names} "
                         f"(or a {prefix}* name, or a number)")
    return value


def _enum_type(field_descriptor):
    """(enum type, prefix of its value names) of an enum field: ReachMode's values are
    REACH_MODE_*, the proto style every graspd enum follows."""
    enum = field_descriptor.enum_type
    prefix = re.sub(r"(?<!^)(?=[A-Z])", "_", enum.name).upper() + "_"
    return getattr(graspd_pb2, enum.name), prefix


# Short names of InitMethod values beyond their own ("coarse_best" works too), and the values
# only the server sends (in RunResult.start and BestUpdate.start).
_INIT_ALIASES = {"coarse": "COARSE_BEST"}
_INIT_UNLISTED = ("POLISH",)
# Short names of parameter enum values beyond their own, by enum type: contact_model "soft" is
# CONTACT_MODEL_SOFT_FINGER ("soft_finger" works too).
_PARAMETER_ENUM_ALIASES = {"ContactModel": {"soft": "SOFT_FINGER"}}


def init_name(value: int) -> str:
    """The short name of an InitMethod value (as plan's ``init`` takes it), e.g. "random" or
    "coarse" for INIT_METHOD_COARSE_BEST; for RunResult.start and BestUpdate.start (where
    "polish" marks a budget's refinement of its best answer)."""
    name = graspd_pb2.InitMethod.Name(value)[len("INIT_METHOD_"):]
    shown = {target: alias for alias, target in _INIT_ALIASES.items()}
    return shown.get(name, name.lower())


def _budget(seconds: float | None,
            evaluations: int | None) -> graspd_pb2.PlanBudget | None:
    """The PlanBudget of plan's budget_seconds and budget_evaluations; None when both are
    None (no budget). A field given as 0 is sent as 0 (no limit of that kind)."""
    if seconds is None and evaluations is None:
        return None
    budget = graspd_pb2.PlanBudget()
    if seconds is not None:
        budget.seconds = seconds
    if evaluations is not None:
        budget.evaluations = evaluations
    return budget


def _certify(certify: float | Mapping[str, Any] | None) -> graspd_pb2.CertifyOptions | None:
    """The CertifyOptions of plan's ``certify``: None (no certificate), seconds as a number,
    or a dict with "seconds" and/or "nodes". An unknown key raises ValueError."""
    if certify is None:
        return None
    if isinstance(certify, Mapping):
        unknown = set(certify) - {"seconds", "nodes"}
        if unknown:
            raise ValueError(f"certify has unknown keys {sorted(unknown)}: "
                             "give 'seconds' and/or 'nodes'")
        options = graspd_pb2.CertifyOptions()
        if certify.get("seconds") is not None:
            options.seconds = float(certify["seconds"])
        if certify.get("nodes") is not None:
            options.nodes = int(certify["nodes"])
        return options
    if isinstance(certify, bool):
        return graspd_pb2.CertifyOptions() if certify else None
    return graspd_pb2.CertifyOptions(seconds=float(certify))


def _vec3(values: Sequence[float]) -> graspd_pb2.Vec3:
    x, y, z = (float(value) for value in values)
    return graspd_pb2.Vec3(x=x, y=y, z=z)


def _parameters(message_type, parameters: Mapping[str, Any] | None):
    """Builds SolverParameters or GraspQualityParameters from a dict of field names.

    Any field of the message can be given by its name, and the conversions below follow the
    field's type in the message's descriptor, so fields added to the proto need no change
    here: an enum field takes a short name such as "paper" for reach_mode (see _enum), a Vec3
    field an (x, y, z) sequence or array (center_of_mass), a field of another message type a
    dict of its own fields; numpy scalars become Python numbers. An unknown name raises
    ValueError.
    """
    fields_by_name = message_type.DESCRIPTOR.fields_by_name

    def field(name, value):
        descriptor = fields_by_name.get(name)
        if descriptor is not None and descriptor.enum_type is not None:
            return _enum(*_enum_type(descriptor), value, name,
                         aliases=_PARAMETER_ENUM_ALIASES.get(descriptor.enum_type.name))
        if value is None:  # unset, as protobuf takes it
            return None
        if descriptor is not None and descriptor.message_type is not None:
            if descriptor.message_type.full_name == "graspd.v1.Vec3":
                return _vec3(points_array([value], name)[0])
            if isinstance(value, Mapping):
                return _parameters(getattr(graspd_pb2, descriptor.message_type.name), value)
        return value.item() if isinstance(value, np.generic) else value

    fields = {name: field(name, value) for name, value in (parameters or {}).items()}
    return message_type(**fields)


def _file_chunks(path: str | os.PathLike) -> Iterator[bytes]:
    with open(path, "rb") as file:
        while chunk := file.read(CHUNK_BYTES):
            yield chunk


def read_token_file(path: str | os.PathLike) -> str:
    """The token of a token file: its first line that is neither empty nor a '#'
    comment, stripped (the format graspd --auth_token_file reads)."""
    with open(path, encoding="ascii") as file:
        for line in file:
            line = line.strip()
            if line and not line.startswith("#"):
                return line
    raise ValueError(f"the token file {path} holds no token")


class GraspdClient:
    """A connection to one graspd server; use it as a context manager or call close().

    ``timeout`` is the deadline of every call in seconds (None: no deadline).
    A ``mesh`` argument is a file path, the file's bytes, the id of a mesh the
    server already holds (64 lower-case hex digits that name no file), or the mesh
    as numpy arrays: ``(vertices, faces)`` (or MeshArrays, or an object with
    ``vertices`` and ``faces`` attributes), vertices (V, 3) float64 and faces
    (F, 3) integer, sent as an OBJ at full double precision (graspd_client.arrays;
    face indices in results are rows of ``faces``). Paths, bytes and arrays are
    hashed locally (SHA-256 of the bytes sent) and uploaded only when the server
    answers NOT_FOUND.
    """

    def __init__(self, address: str, timeout: float | None = 60.0,
                 channel_options: Iterable[tuple[str, Any]] = (), *, tls: bool = False,
                 root_certificates: bytes | None = None, private_key: bytes | None = None,
                 certificate_chain: bytes | None = None, token: str | None = None) -> None:
        """``address``: any gRPC target, e.g. "127.0.0.1:50051" or, for several
        replicas, "ipv4:127.0.0.1:50051,127.0.0.1:50052" with
        ``channel_options=[("grpc.lb_policy_name", "round_robin")]``.
        ``channel_options`` are passed to the channel and override the client's
        own (gRPC keeps the first of two equal keys).

        Security (graspd --tls_cert_file, --tls_client_ca_file, --auth_token_file):
        ``tls=True`` (implied by any of the PEM arguments) connects with TLS;
        ``root_certificates``: PEM bytes of the CA to trust (None: the system's);
        ``private_key`` and ``certificate_chain``: PEM bytes of a client
        certificate for mutual TLS. ``token`` is sent as "authorization: Bearer
        <token>" metadata on every call (see read_token_file). Default:
        plaintext, no token.
        """
        options = {"grpc.max_receive_message_length": _MAX_RECEIVE_BYTES}
        options.update(channel_options)
        if (private_key is None) != (certificate_chain is None):
            raise ValueError("private_key and certificate_chain go together (mutual TLS)")
        if tls or root_certificates is not None or certificate_chain is not None:
            credentials = grpc.ssl_channel_credentials(
                root_certificates=root_certificates, private_key=private_key,
                certificate_chain=certificate_chain)
            self._channel = grpc.secure_channel(address, credentials,
                                                options=list(options.items()))
        else:
            self._channel = grpc.insecure_channel(address, options=list(options.items()))
        # Metadata rather than grpc call credentials: gRPC refuses those on plaintext
        # channels, and graspd also accepts tokens there (e.g. behind a TLS proxy).
        self._metadata = (("authorization", "Bearer " + token),) if token else None
        self._stub = graspd_pb2_grpc.GraspPlannerStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)
        self._timeout = timeout

    def __enter__(self) -> GraspdClient:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def close(self) -> None:
        """Closes the channel."""
        self._channel.close()

    def upload_file(self, path: str | os.PathLike,
                    format: str | int | None = None) -> UploadResult:
        """Uploads a mesh file; ``format`` is "obj", "ply", ... (None: from the file name)."""
        return self._upload(_file_chunks(path), os.path.basename(os.fspath(path)),
                            os.path.getsize(path), format)

    def upload_bytes(self, data: bytes | bytearray | memoryview, file_name: str = "",
                     format: str | int | None = None) -> UploadResult:
        """Uploads a mesh file's bytes; ``file_name`` only helps guess the format."""
        data = bytes(data)
        chunks = (data[i:i + CHUNK_BYTES] for i in range(0, len(data), CHUNK_BYTES))
        return self._upload(chunks, file_name, len(data), format)

    def upload_arrays(self, vertices: Any, faces: Any) -> UploadResult:
        """Uploads a mesh given as arrays (see the class docstring); the id is the SHA-256 of
        graspd_client.arrays.encode_obj(vertices, faces). Bad arrays raise ValueError or
        TypeError before anything is sent."""
        return self.upload_bytes(encode_obj(vertices, faces), file_name="arrays.obj",
                                 format="obj")

    def plan(self, mesh: Mesh, *, parameters: Mapping[str, Any] | None = None,
             restarts: int = 1, seed: int = 0, init: str | int | None = None,
             initial_faces: Sequence[int] | np.ndarray | None = None,
             on_level: Callable[[graspd_pb2.LevelUpdate], Any] | None = None,
             timeout: float | None = None, format: str | int | None = None,
             budget_seconds: float | None = None, budget_evaluations: int | None = None,
             on_best: Callable[[graspd_pb2.BestUpdate], Any] | None = None,
             certify: float | bool | Mapping[str, Any] | None = None,
             on_bound: Callable[[graspd_pb2.BoundUpdate], Any] | None = None) -> PlanOutcome:
        """Plans a grasp on ``mesh`` and returns a PlanOutcome (``outcome.best``: the best
        grasp with numpy arrays; ``outcome.result``: the PlanResult message).

        ``mesh``: a path, bytes, a mesh id or arrays (see the class docstring);
        ``format`` ("obj", "ply", ...; None: from the file name or contents) applies
        to paths and bytes only.

        ``parameters``: SolverParameters field names to values, e.g.
        {"reach_bound": 0.133} (normalised units); unset ones take the paper's
        defaults. ``reach_mode`` is "strict" (the default: the best grasp with
        R <= r; ``result.warning`` says when there was none) or "paper" (the
        climb's end as it is), a ReachMode name or number; an unknown name
        raises ValueError. ``contact_model`` is "point" (the default, the
        paper's) or "soft" (soft fingers: each contact also resists torsion
        about its normal up to ``torsional_friction``, gamma, 0..1 normalised
        units, default 0.05, times the normal force; what a two-finger gripper,
        {"contacts": 2}, needs). ``init``: "random", "kmeans", "given" or "coarse"
        (INIT_METHOD_COARSE_BEST: one run from each of a coarse level's best
        grasps; ``restarts`` is ignored), or an InitMethod name or number (None:
        "given" iff ``initial_faces``, level-0 face indices, are given).
        ``on_level`` is called with each LevelUpdate as it arrives. ``timeout``:
        deadline of each Plan call in seconds (None: the client's).

        Budget planning: ``budget_seconds`` (wall time, 0..3600) and/or
        ``budget_evaluations`` (exact Q evaluations, 0..1e9; reproducible for a
        seed) make the server run as many runs as the budget buys (coarse-search
        starts first, then random ones) instead of ``restarts`` runs; a budget is
        sent iff either is not None, and at least one must be above 0. ``init``
        must then be None, "random" or "given" and ``restarts`` 1. ``on_best`` is
        called with each BestUpdate (a strictly better answer) as it arrives;
        ``result.budget`` reports what the budget bought. The deadline
        (``timeout``) must be longer than ``budget_seconds``, or the call fails
        with DEADLINE_EXCEEDED instead of answering.

        Certification: ``certify`` (seconds, e.g. 2.0; True for the default 1 s; or a dict
        {"seconds": S, "nodes": N}, seconds 0..600, nodes 0..1e9, a node budget alone being
        reproducible) makes the server bound, after the solve, the best Q of any reachable
        level-0 grasp. ``on_bound`` is called with each BoundUpdate as the bound tightens;
        ``outcome.optimality`` has the upper bound and the answer's gap
        ((bound - Q) / bound; ``exact``: certified optimal). A better reachable grasp the
        search evaluated becomes ``result.best`` (``optimality.from_certificate``). The
        deadline must cover the plan and this budget.
        """
        request = graspd_pb2.PlanRequest(
            parameters=_parameters(graspd_pb2.SolverParameters, parameters),
            init_method=_enum(graspd_pb2.InitMethod, "INIT_METHOD_", init, "init",
                              _INIT_ALIASES, _INIT_UNLISTED),
            initial_faces=face_indices(initial_faces if initial_faces is not None else [],
                                       "initial_faces"),
            restarts=restarts,
            seed=seed,
            budget=_budget(budget_seconds, budget_evaluations),
            certify=_certify(certify))
        updates = []
        best_updates = []
        bound_updates = []

        def plan_by_id(mesh_id):
            request.mesh_id = mesh_id
            return self._stream_plan(request, updates, on_level, best_updates, on_best,
                                     timeout, bound_updates, on_bound)

        result, uploaded = self._with_upload(mesh, format, plan_by_id)
        return PlanOutcome(result, updates, uploaded, best_updates, bound_updates)

    def evaluate(self, mesh: Mesh, faces: Sequence[int] | np.ndarray,
                 parameters: Mapping[str, Any] | None = None,
                 format: str | int | None = None) -> graspd_pb2.Grasp:
        """Scores the grasp whose contacts are the midpoints of level-0 ``faces`` (face
        indices of ``mesh``: a path, bytes, a mesh id or arrays, see the class docstring).

        ``parameters``: GraspQualityParameters field names to values, e.g.
        {"contact_model": "soft", "torsional_friction": 0.05} for soft fingers. Returns a
        graspd_pb2.Grasp (q, reachability, theta, contacts in both frames);
        grasp_arrays(grasp) gives its contacts and normals as numpy arrays.
        """
        request = graspd_pb2.EvaluateGraspRequest(
            parameters=_parameters(graspd_pb2.GraspQualityParameters, parameters))
        request.faces.faces.extend(face_indices(faces, "faces"))

        def evaluate_by_id(mesh_id):
            request.faces.mesh_id = mesh_id
            return self._call(self._stub.EvaluateGrasp, request).grasp

        return self._with_upload(mesh, format, evaluate_by_id)[0]

    def evaluate_points(self, positions: Points, normals: Points,
                        parameters: Mapping[str, Any] | None = None) -> graspd_pb2.Grasp:
        """Scores contacts given as (x, y, z) points and inward unit normals: (m, 3) arrays
        or sequences of triples (a wrong shape or a non-finite value raises ValueError).

        Points are in the normalised frame (normalised units). Returns a
        graspd_pb2.Grasp without faces or contacts_original.
        """
        positions = points_array(positions, "positions")
        normals = points_array(normals, "normals")
        if len(positions) != len(normals):
            raise ValueError(f"{len(positions)} positions but {len(normals)} normals")
        request = graspd_pb2.EvaluateGraspRequest(
            points=graspd_pb2.PointContacts(positions=[_vec3(p) for p in positions],
                                            normals=[_vec3(n) for n in normals]),
            parameters=_parameters(graspd_pb2.GraspQualityParameters, parameters))
        return self._call(self._stub.EvaluateGrasp, request).grasp

    def get_mesh(self, mesh_id: str) -> graspd_pb2.GetMeshResponse:
        """Returns the GetMeshResponse (stats, built hierarchies) of a stored mesh."""
        return self._call(self._stub.GetMesh, graspd_pb2.GetMeshRequest(mesh_id=mesh_id))

    def health(self, service: str = "") -> str:
        """Returns the serving status name, e.g. "SERVING" ("": the whole server)."""
        response = self._call(self._health.Check,
                              health_pb2.HealthCheckRequest(service=service))
        return health_pb2.HealthCheckResponse.ServingStatus.Name(response.status)

    def _call(self, method, request, timeout=None):
        try:
            return method(request, timeout=self._timeout if timeout is None else timeout,
                          metadata=self._metadata)
        except grpc.RpcError as error:
            raise GraspdError.from_rpc_error(error) from error

    def _upload(self, chunks, file_name, total_bytes, format):
        # Mapped here, not in the generator gRPC runs, so that a bad name raises ValueError.
        format_value = _enum(graspd_pb2.MeshFormat, "MESH_FORMAT_", format, "format")

        def requests():
            yield graspd_pb2.UploadMeshRequest(metadata=graspd_pb2.UploadMeshMetadata(
                format=format_value,
                total_bytes=total_bytes,
                file_name=file_name))
            for chunk in chunks:
                yield graspd_pb2.UploadMeshRequest(chunk=chunk)

        response = self._call(self._stub.UploadMesh, requests())
        return UploadResult(response.mesh_id, response.stats, response.already_present)

    def _with_upload(self, mesh, format, call):
        """Runs call(mesh_id); on NOT_FOUND uploads the mesh and runs it once more.

        Returns (call's result, whether the mesh was uploaded).
        """
        arrays = None if isinstance(mesh, (str, os.PathLike)) else as_mesh_arrays(mesh)
        if arrays is not None:
            if format is not None:
                raise ValueError("format is for paths and bytes: arrays are sent as OBJ")
            data = encode_obj(*arrays)  # validates them before anything is sent
            mesh_id = hashlib.sha256(data).hexdigest()

            def upload():
                return self.upload_bytes(data, file_name="arrays.obj", format="obj")
        elif isinstance(mesh, (bytes, bytearray, memoryview)):
            mesh_id = hashlib.sha256(mesh).hexdigest()

            def upload():
                return self.upload_bytes(mesh, format=format)
        elif isinstance(mesh, str) and _MESH_ID.fullmatch(mesh) and not os.path.exists(mesh):
            mesh_id, upload = mesh, None
        else:
            with open(mesh, "rb") as file:
                mesh_id = hashlib.file_digest(file, "sha256").hexdigest()

            def upload():
                return self.upload_file(mesh, format=format)
        try:
            return call(mesh_id), False
        except GraspdError as error:
            if error.code != "NOT_FOUND" or upload is None:
                raise
        return call(upload().mesh_id), True

    def _stream_plan(self, request, updates, on_level, best_updates, on_best, timeout,
                     bound_updates=None, on_bound=None):
        stream = self._stub.Plan(request, timeout=self._timeout if timeout is None else timeout,
                                 metadata=self._metadata)
        result = None
        try:
            for response in stream:
                if result is not None:
                    raise GraspdError("INTERNAL", "the Plan stream went on after its PlanResult")
                kind = response.WhichOneof("update")
                if kind == "level_update":
                    updates.append(response.level_update)
                    if on_level is not None:
                        on_level(response.level_update)
                elif kind == "best_update":
                    best_updates.append(response.best_update)
                    if on_best is not None:
                        on_best(response.best_update)
                elif kind == "bound_update":
                    if bound_updates is not None:
                        bound_updates.append(response.bound_update)
                    if on_bound is not None:
                        on_bound(response.bound_update)
                elif kind == "result":
                    result = response.result
        except grpc.RpcError as error:
            raise GraspdError.from_rpc_error(error) from error
        finally:
            stream.cancel()
        if result is None:
            raise GraspdError("INTERNAL", "the Plan stream ended without a PlanResult")
        return result
