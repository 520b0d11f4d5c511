"""Blocking client of graspd.v1.GraspPlanner (proto/graspd/v1/graspd.proto).

Frames and units are the proto's: Q, R, r, theta, contacts_normalized and the
centre of mass are in the mesh's normalised frame (the mesh fits the unit
ball); *_original fields are in the uploaded file's frame and unit.
"""

import dataclasses
import hashlib
import os
import re

import grpc

from graspd.v1 import graspd_pb2, graspd_pb2_grpc
import health_pb2
import health_pb2_grpc

from graspd_client.errors import GraspdError

CHUNK_BYTES = 64 * 1024
_MAX_RECEIVE_BYTES = 64 * 1024 * 1024
_MESH_ID = re.compile(r"[0-9a-f]{64}")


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
    updates: list  # every graspd_pb2.LevelUpdate, in arrival order
    uploaded: bool  # the server did not know the mesh, so it was uploaded
    # Budget planning: every graspd_pb2.BestUpdate, in arrival order (each strictly better
    # than the one before; the last is result.best). Empty without a budget.
    best_updates: list = dataclasses.field(default_factory=list)


def _enum(enum_type, prefix, value, what, aliases=None, unlisted=()):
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


# SolverParameters fields that are enums: (enum type, prefix of its value names).
_ENUM_PARAMETERS = {"reach_mode": (graspd_pb2.ReachMode, "REACH_MODE_")}

# Short names of InitMethod values beyond their own ("coarse_best" works too), and the values
# only the server sends (in RunResult.start and BestUpdate.start).
_INIT_ALIASES = {"coarse": "COARSE_BEST"}
_INIT_UNLISTED = ("POLISH",)


def init_name(value):
    """The short name of an InitMethod value (as plan's ``init`` takes it), e.g. "random" or
    "coarse" for INIT_METHOD_COARSE_BEST; for RunResult.start and BestUpdate.start (where
    "polish" marks a budget's refinement of its best answer)."""
    name = graspd_pb2.InitMethod.Name(value)[len("INIT_METHOD_"):]
    shown = {target: alias for alias, target in _INIT_ALIASES.items()}
    return shown.get(name, name.lower())


def _budget(seconds, evaluations):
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


def _vec3(values):
    x, y, z = values
    return graspd_pb2.Vec3(x=x, y=y, z=z)


def _parameters(message_type, parameters):
    """Builds SolverParameters or GraspQualityParameters from a dict of field names.

    An (x, y, z) sequence (center_of_mass) becomes a Vec3; reach_mode may be "strict" or
    "paper" (see _enum); an unknown name raises ValueError.
    """
    def field(name, value):
        if name in _ENUM_PARAMETERS:
            return _enum(*_ENUM_PARAMETERS[name], value, name)
        return _vec3(value) if isinstance(value, (list, tuple)) else value

    fields = {name: field(name, value) for name, value in (parameters or {}).items()}
    return message_type(**fields)


def _file_chunks(path):
    with open(path, "rb") as file:
        while chunk := file.read(CHUNK_BYTES):
            yield chunk


def read_token_file(path):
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
    A ``mesh`` argument is a file path, the file's bytes, or the id of a mesh the
    server already holds (64 lower-case hex digits that name no file); paths and
    bytes are hashed locally (SHA-256) and uploaded only when the server answers
    NOT_FOUND.
    """

    def __init__(self, address, timeout=60.0, channel_options=(), *, tls=False,
                 root_certificates=None, private_key=None, certificate_chain=None,
                 token=None):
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

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def close(self):
        """Closes the channel."""
        self._channel.close()

    def upload_file(self, path, format=None):
        """Uploads a mesh file; ``format`` is "obj", "ply", ... (None: from the file name)."""
        return self._upload(_file_chunks(path), os.path.basename(path),
                            os.path.getsize(path), format)

    def upload_bytes(self, data, file_name="", format=None):
        """Uploads a mesh file's bytes; ``file_name`` only helps guess the format."""
        data = bytes(data)
        chunks = (data[i:i + CHUNK_BYTES] for i in range(0, len(data), CHUNK_BYTES))
        return self._upload(chunks, file_name, len(data), format)

    def plan(self, mesh, *, parameters=None, restarts=1, seed=0, init=None,
             initial_faces=None, on_level=None, timeout=None, format=None,
             budget_seconds=None, budget_evaluations=None, on_best=None):
        """Plans a grasp on ``mesh`` and returns a PlanOutcome.

        ``parameters``: SolverParameters field names to values, e.g.
        {"reach_bound": 0.133} (normalised units); unset ones take the paper's
        defaults. ``reach_mode`` is "strict" (the default: the best grasp with
        R <= r; ``result.warning`` says when there was none) or "paper" (the
        climb's end as it is), a ReachMode name or number; an unknown name
        raises ValueError. ``init``: "random", "kmeans", "given" or "coarse"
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
        """
        request = graspd_pb2.PlanRequest(
            parameters=_parameters(graspd_pb2.SolverParameters, parameters),
            init_method=_enum(graspd_pb2.InitMethod, "INIT_METHOD_", init, "init",
                              _INIT_ALIASES, _INIT_UNLISTED),
            initial_faces=initial_faces or [],
            restarts=restarts,
            seed=seed,
            budget=_budget(budget_seconds, budget_evaluations))
        updates = []
        best_updates = []

        def plan_by_id(mesh_id):
            request.mesh_id = mesh_id
            return self._stream_plan(request, updates, on_level, best_updates, on_best,
                                     timeout)

        result, uploaded = self._with_upload(mesh, format, plan_by_id)
        return PlanOutcome(result, updates, uploaded, best_updates)

    def evaluate(self, mesh, faces, parameters=None, format=None):
        """Scores the grasp whose contacts are the midpoints of level-0 ``faces``.

        ``parameters``: GraspQualityParameters field names to values. Returns a
        graspd_pb2.Grasp (q, reachability, theta, contacts in both frames).
        """
        request = graspd_pb2.EvaluateGraspRequest(
            parameters=_parameters(graspd_pb2.GraspQualityParameters, parameters))
        request.faces.faces.extend(faces)

        def evaluate_by_id(mesh_id):
            request.faces.mesh_id = mesh_id
            return self._call(self._stub.EvaluateGrasp, request).grasp

        return self._with_upload(mesh, format, evaluate_by_id)[0]

    def evaluate_points(self, positions, normals, parameters=None):
        """Scores contacts given as (x, y, z) points and inward unit normals.

        Points are in the normalised frame (normalised units). Returns a
        graspd_pb2.Grasp without faces or contacts_original.
        """
        request = graspd_pb2.EvaluateGraspRequest(
            points=graspd_pb2.PointContacts(positions=[_vec3(p) for p in positions],
                                            normals=[_vec3(n) for n in normals]),
            parameters=_parameters(graspd_pb2.GraspQualityParameters, parameters))
        return self._call(self._stub.EvaluateGrasp, request).grasp

    def get_mesh(self, mesh_id):
        """Returns the GetMeshResponse (stats, built hierarchies) of a stored mesh."""
        return self._call(self._stub.GetMesh, graspd_pb2.GetMeshRequest(mesh_id=mesh_id))

    def health(self, service=""):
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
        if isinstance(mesh, (bytes, bytearray, memoryview)):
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

    def _stream_plan(self, request, updates, on_level, best_updates, on_best, timeout):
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
                elif kind == "result":
                    result = response.result
        except grpc.RpcError as error:
            raise GraspdError.from_rpc_error(error) from error
        finally:
            stream.cancel()
        if result is None:
            raise GraspdError("INTERNAL", "the Plan stream ended without a PlanResult")
        return result
