"""The installed graspd_client package against the real graspd at $GRASPD_SERVER: meshes and
results as numpy arrays, validation, and what pip installed (the stubs of the current proto/,
the dependencies from Debian, an sdist that builds on its own).

Run through tests/clients/with_server.sh with the python of the virtual environment that
tests/clients/install_python_package.sh made ($GRASPD_PYTHON_VENV); $GRASPD_PROTOC is protoc.
"""

import hashlib
import os
import pathlib
import subprocess
import sys
import tarfile
import tempfile
import types
import unittest
import zipfile

import numpy as np
from google.protobuf import descriptor_pb2

import graspd_client
from graspd_client import (GraspArrays, GraspdClient, GraspdError, MeshArrays, encode_obj,
                           grasp_arrays, graspd_pb2, validate_mesh)

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
MESHES = REPOSITORY / "tests" / "data" / "meshes"
SPOT = MESHES / "spot.obj"
PARAMETERS = {"reach_bound": 0.3}


def read_obj(path):
    """(vertices, faces) of a triangle OBJ ("f a/t b/t c/t" records), read exactly."""
    vertices, faces = [], []
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields and fields[0] == "v":
            vertices.append([float(x) for x in fields[1:4]])
        elif fields and fields[0] == "f":
            assert len(fields) == 4, line
            faces.append([int(corner.split("/")[0]) - 1 for corner in fields[1:]])
    return np.array(vertices, dtype=np.float64), np.array(faces, dtype=np.int64)


def run(command, **kwargs):
    """Runs a command; a failure shows its output."""
    completed = subprocess.run(command, capture_output=True, text=True, check=False, **kwargs)
    if completed.returncode != 0:
        raise AssertionError(f"{command} exited {completed.returncode}:\n{completed.stdout}"
                             f"{completed.stderr}")
    return completed


def without_json_names(file):
    """The FileDescriptorProto without fields' json_name, which protoc's descriptor sets carry
    and the descriptors compiled into *_pb2.py leave out."""
    def strip(messages):
        for message in messages:
            for field in list(message.field) + list(message.extension):
                field.ClearField("json_name")
            strip(message.nested_type)
    strip(file.message_type)
    return file


def tetrahedron():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int64)
    return vertices, faces


class InstalledPackageTest(unittest.TestCase):
    def test_imported_from_the_virtual_environment_not_the_source_tree(self):
        venv = pathlib.Path(os.environ["GRASPD_PYTHON_VENV"]).resolve()
        self.assertEqual(pathlib.Path(sys.prefix).resolve(), venv)
        package = pathlib.Path(graspd_client.__file__).resolve()
        self.assertTrue(package.is_relative_to(venv), package)
        self.assertFalse(package.is_relative_to(REPOSITORY / "client"), package)
        self.assertEqual(pathlib.Path(graspd_pb2.__file__).resolve().parent,
                         package.parent / "_proto")
        # Nothing generated was written into the source tree.
        self.assertEqual(sorted(p.name for p in (REPOSITORY / "client" / "python" /
                                                 "graspd_client").rglob("*_pb2*")), [])
        # The dependencies are Debian's, seen through --system-site-packages.
        import google.protobuf
        import grpc
        for module in (np, grpc, google.protobuf):
            with self.subTest(module.__name__):
                self.assertTrue(module.__file__.startswith("/usr/lib/python3/dist-packages/"),
                                module.__file__)
        self.assertTrue((package.parent / "py.typed").is_file())
        self.assertTrue((package.parent / "_proto" / "graspd_pb2.pyi").is_file())

    def test_public_api_is_typed_and_documented(self):
        import inspect
        import typing
        functions = [graspd_client.encode_obj, graspd_client.validate_mesh,
                     graspd_client.grasp_arrays, graspd_client.init_name,
                     graspd_client.read_token_file, GraspArrays.from_proto]
        functions += [member for name, member in inspect.getmembers(GraspdClient,
                                                                    inspect.isfunction)
                      if not name.startswith("_") or name == "__init__"]
        self.assertGreaterEqual(len(functions), 15)
        for function in functions:
            with self.subTest(function.__qualname__):
                self.assertTrue(inspect.getdoc(function), "no docstring")
                hints = typing.get_type_hints(function)  # every annotation resolves
                self.assertIn("return", hints)
                parameters = [name for name in inspect.signature(function).parameters
                              if name not in ("self", "cls")]
                self.assertEqual([name for name in parameters if name not in hints], [])
        self.assertEqual(typing.get_type_hints(GraspdClient.plan)["return"],
                         graspd_client.PlanOutcome)
        for cls in (GraspdClient, GraspArrays, MeshArrays, graspd_client.PlanOutcome,
                    graspd_client.UploadResult, GraspdError):
            self.assertTrue(inspect.getdoc(cls), cls)

    def test_installed_stubs_are_those_of_the_current_proto(self):
        # The descriptor compiled into the installed graspd_pb2 equals protoc's of proto/ now.
        for include, proto, module in [
                (REPOSITORY / "proto", "graspd/v1/graspd.proto", graspd_pb2),
                (REPOSITORY / "proto" / "grpc" / "health" / "v1", "health.proto",
                 graspd_client._stubs.health_pb2)]:
            with self.subTest(proto), tempfile.TemporaryDirectory() as scratch:
                out = pathlib.Path(scratch, "set.pb")
                run([os.environ.get("GRASPD_PROTOC", "protoc"), f"-I{include}",
                     f"--descriptor_set_out={out}", str(include / proto)])
                expected = descriptor_pb2.FileDescriptorSet.FromString(out.read_bytes()).file[0]
                installed = descriptor_pb2.FileDescriptorProto.FromString(
                    module.DESCRIPTOR.serialized_pb)
                self.assertEqual(installed.name, proto)
                self.assertGreater(len(installed.message_type), 0)
                self.assertEqual(installed, without_json_names(expected))

    def test_sdist_carries_the_protos_and_builds_a_wheel_elsewhere(self):
        with tempfile.TemporaryDirectory() as scratch:
            scratch = pathlib.Path(scratch)
            run([sys.executable, "setup.py", "-q", "sdist", "-d", str(scratch)],
                cwd=REPOSITORY / "client" / "python")
            (sdist,) = scratch.glob("graspd*.tar.gz")
            with tarfile.open(sdist) as archive:
                names = archive.getnames()
                archive.extractall(scratch / "src")
            root = sdist.name[:-len(".tar.gz")]
            for name in ("proto/graspd/v1/graspd.proto", "proto/grpc/health/v1/health.proto",
                         "setup.py", "pyproject.toml", "graspd_client/arrays.py"):
                self.assertIn(f"{root}/{name}", names)
            self.assertEqual([name for name in names if "_pb2" in name], [])
            # Outside the checkout (no ../../proto) and without GRASPD_PROTO_DIR.
            env = {k: v for k, v in os.environ.items() if k != "GRASPD_PROTO_DIR"}
            run([sys.executable, "-m", "pip", "wheel", "-q", "--no-build-isolation",
                 "--no-index", "--no-deps", "--no-cache-dir", "-w", str(scratch / "wheels"),
                 str(scratch / "src" / root)], env=env)
            (wheel,) = (scratch / "wheels").glob("graspd*.whl")
            with zipfile.ZipFile(wheel) as archive:
                names = archive.namelist()
                generated = archive.read("graspd_client/_proto/graspd_pb2_grpc.py").decode()
            for name in ("graspd_pb2.py", "graspd_pb2.pyi", "graspd_pb2_grpc.py",
                         "health_pb2.py", "health_pb2_grpc.py", "__init__.py"):
                self.assertIn(f"graspd_client/_proto/{name}", names)
            self.assertIn("from . import graspd_pb2 as ", generated)
            self.assertNotIn("from graspd.v1 import", generated)


class ArraysTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.client = GraspdClient(os.environ["GRASPD_SERVER"], timeout=120)
        cls.vertices, cls.faces = read_obj(SPOT)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()

    def test_arrays_plan_exactly_like_the_file(self):
        from_file = self.client.plan(str(SPOT), parameters=PARAMETERS, seed=4)
        from_arrays = self.client.plan((self.vertices, self.faces), parameters=PARAMETERS,
                                       seed=4)
        data = encode_obj(self.vertices, self.faces)
        self.assertEqual(from_arrays.result.mesh_id, hashlib.sha256(data).hexdigest())
        self.assertNotEqual(from_arrays.result.mesh_id, from_file.result.mesh_id)
        self.assertEqual(list(from_arrays.result.level_faces),
                         list(from_file.result.level_faces))
        # The same doubles and the same face order: the same grasp, bit for bit.
        best, expected = from_arrays.best, from_file.best
        np.testing.assert_array_equal(best.faces, expected.faces)
        np.testing.assert_array_equal(best.contacts_original, expected.contacts_original)
        np.testing.assert_array_equal(best.contacts_normalized, expected.contacts_normalized)
        np.testing.assert_array_equal(best.normals, expected.normals)
        self.assertEqual(best.q, expected.q)
        self.assertEqual(self.client.get_mesh(from_arrays.result.mesh_id).stats.faces,
                         len(self.faces))

    def test_no_digit_is_lost(self):
        # Coordinates that need all 17 digits, around 1000: float32 would move them by ~1e-5.
        rng = np.random.default_rng(5)
        vertices = self.vertices / 3.0 + 1000.0 + rng.uniform(-1e-9, 1e-9, self.vertices.shape)
        outcome = self.client.plan((vertices, self.faces), parameters=PARAMETERS, seed=4)
        self.assertTrue(outcome.uploaded)
        best = outcome.best
        midpoints = vertices[self.faces[best.faces]].mean(axis=1)
        np.testing.assert_allclose(best.contacts_original, midpoints, rtol=0, atol=1e-10)
        # The check could fail: the float32 positions' midpoints are far off.
        as_float32 = vertices.astype(np.float32).astype(np.float64)
        self.assertGreater(np.abs(as_float32[self.faces[best.faces]].mean(axis=1)
                                  - midpoints).max(), 1e-6)
        # The text itself reads back as the same doubles.
        lines = encode_obj(vertices, self.faces).decode().splitlines()
        sent = np.array([[float(x) for x in line.split()[1:]] for line in lines
                         if line.startswith("v ")])
        np.testing.assert_array_equal(sent, vertices)

    def test_same_arrays_same_id_and_no_second_upload(self):
        vertices, faces = tetrahedron()
        vertices = vertices * 0.5 + np.array([0.1, 0.2, 0.3]) + 1e-3 * np.random.rand(1)
        upload = self.client.upload_arrays(vertices, faces)
        self.assertFalse(upload.already_present)
        self.assertEqual(upload.mesh_id, hashlib.sha256(encode_obj(vertices, faces)).hexdigest())
        self.assertEqual((upload.stats.vertices, upload.stats.faces), (4, 4))
        # float32 / int32 arrays, MeshArrays and an object with vertices and faces (trimesh's
        # shape) are the same mesh when their values are.
        for mesh in [MeshArrays(vertices, faces), (vertices.tolist(), faces.astype(np.int32)),
                     types.SimpleNamespace(vertices=vertices, faces=faces)]:
            with self.subTest(type(mesh).__name__):
                outcome = self.client.plan(mesh, parameters={"coarsening_steps": 1,
                                                             "top_faces": 4})
                self.assertFalse(outcome.uploaded)
                self.assertEqual(outcome.result.mesh_id, upload.mesh_id)

    def test_evaluate_takes_arrays_and_numpy_faces(self):
        best = self.client.plan((self.vertices, self.faces), parameters=PARAMETERS,
                                seed=6).best
        grasp = self.client.evaluate((self.vertices, self.faces), best.faces,
                                     parameters=PARAMETERS)
        self.assertIsInstance(grasp, graspd_pb2.Grasp)
        evaluated = grasp_arrays(grasp)
        self.assertEqual(evaluated.q, best.q)
        np.testing.assert_array_equal(evaluated.faces, best.faces)
        np.testing.assert_array_equal(evaluated.contacts_original, best.contacts_original)
        by_points = grasp_arrays(self.client.evaluate_points(
            best.contacts_normalized, best.normals, parameters=PARAMETERS))
        self.assertAlmostEqual(by_points.q, best.q, delta=1e-12)
        self.assertEqual(by_points.faces.shape, (0,))
        self.assertEqual(by_points.contacts_original.shape, (0, 3))
        # The centre of mass as an array reaches the server: off-centre scores differently.
        moved = self.client.evaluate((self.vertices, self.faces), best.faces,
                                     parameters={**PARAMETERS,
                                                 "center_of_mass": np.array([0.2, 0.0, 0.0])})
        self.assertNotAlmostEqual(moved.q, best.q, delta=1e-9)

    def test_results_are_numpy_arrays_in_both_frames(self):
        outcome = self.client.plan((self.vertices, self.faces), parameters=PARAMETERS,
                                   seed=2, restarts=2)
        best = outcome.best
        self.assertIsInstance(best, GraspArrays)
        self.assertEqual(best.faces.dtype, np.int64)
        self.assertEqual(best.faces.shape, (3,))
        for name in ("contacts_normalized", "contacts_original", "normals"):
            with self.subTest(name):
                array = getattr(best, name)
                self.assertEqual(array.dtype, np.float64)
                self.assertEqual(array.shape, (3, 3))
                self.assertFalse(array.flags.writeable)
                np.testing.assert_array_equal(
                    array, [(p.x, p.y, p.z) for p in getattr(outcome.result.best, name)])
        np.testing.assert_allclose(np.linalg.norm(best.normals, axis=1), 1.0, atol=1e-12)
        self.assertTrue(np.all(np.linalg.norm(best.contacts_normalized, axis=1) <= 1 + 1e-12))
        # Original = the faces' midpoints in the caller's frame.
        np.testing.assert_allclose(best.contacts_original,
                                   self.vertices[self.faces[best.faces]].mean(axis=1),
                                   rtol=0, atol=1e-12)
        self.assertEqual((best.q, best.reachability, best.theta, best.force_closed,
                          best.reachable, best.level),
                         (outcome.result.best.q, outcome.result.best.reachability,
                          outcome.result.best.theta, outcome.result.best.force_closed,
                          outcome.result.best.reachable, 0))
        level = grasp_arrays(outcome.updates[0].grasp)
        self.assertEqual(level.level, outcome.updates[0].level)
        self.assertEqual(level.contacts_normalized.shape, (3, 3))


class ParametersTest(unittest.TestCase):
    """Parameters are converted by the field types of the generated messages, so fields the
    proto gains need no client change: every enum field takes its values' short names."""

    def test_every_enum_parameter_takes_short_and_full_names(self):
        from graspd_client.client import _parameters
        enum_fields = 0
        for message_type in (graspd_pb2.SolverParameters, graspd_pb2.GraspQualityParameters):
            for field in message_type.DESCRIPTOR.fields:
                if field.enum_type is None:
                    continue
                enum_fields += 1
                names = [value.name for value in field.enum_type.values]
                prefix = os.path.commonprefix(names)
                prefix = prefix[:prefix.rindex("_") + 1]  # e.g. REACH_MODE_
                for value in field.enum_type.values:
                    short = value.name[len(prefix):].lower()  # e.g. paper
                    for given in (short, short.upper(), value.name, value.name.lower(),
                                  value.number):
                        with self.subTest(message_type.__name__, field=field.name,
                                          given=given):
                            message = _parameters(message_type, {field.name: given})
                            self.assertEqual(getattr(message, field.name), value.number)
        self.assertGreaterEqual(enum_fields, 1)  # reach_mode at least
        self.assertEqual(_parameters(graspd_pb2.SolverParameters,
                                     {"reach_mode": "paper"}).reach_mode,
                         graspd_pb2.REACH_MODE_PAPER)
        com = _parameters(graspd_pb2.SolverParameters,
                          {"center_of_mass": np.array([1, 2, 3]), "contacts": np.int64(4)})
        self.assertEqual((com.center_of_mass.x, com.center_of_mass.z, com.contacts), (1, 3, 4))


class ValidationTest(unittest.TestCase):
    """Bad arrays fail in the client with a clear error, before anything is sent: the client
    points at a port nobody listens on, so any call would fail UNAVAILABLE instead."""

    @classmethod
    def setUpClass(cls):
        cls.client = GraspdClient("127.0.0.1:1", timeout=5)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()

    def test_bad_meshes_raise_before_sending(self):
        v, f = tetrahedron()
        cases = [
            ("vertices 2-D", (v[:, :2], f), ValueError, r"vertices must have shape \(V, 3\), "
             r"got shape \(4, 2\)"),
            ("vertices 1-D", (v.ravel(), f), ValueError, r"vertices must have shape \(V, 3\)"),
            ("too few vertices", (v[:2], np.array([[0, 1, 0]])), ValueError,
             "at least 3 vertices"),
            ("complex", (v.astype(complex), f), TypeError, "vertices must be a real float"),
            ("strings", (v.astype(str), f), TypeError, "vertices must be a real float"),
            ("nan", (np.where(v == 1, np.nan, v), f), ValueError,
             r"vertices must be finite: vertex 1 is \[nan, 0.0, 0.0\]"),
            ("inf", (np.where(v == 1, np.inf, v), f), ValueError, "must be finite"),
            ("float faces", (v, f.astype(np.float64)), TypeError,
             r"faces must be an integer array, got dtype float64 \(faces.astype"),
            ("bool faces", (v, f.astype(bool)), TypeError, "faces must be an integer array"),
            ("quads", (v, np.array([[0, 1, 2, 3]])), ValueError,
             r"faces must have shape \(F, 3\) \(triangles\), got shape \(1, 4\)"),
            ("no faces", (v, np.zeros((0, 3), dtype=np.int64)), ValueError,
             "at least one face"),
            ("index too large", (v, f + 1), ValueError,
             r"faces must index the 4 vertices \(0-based\): face 1 is \[1, 2, 4\] "
             r"\(3 faces out of range\)"),
            ("negative index", (v, -f), ValueError, "face 0 is"),
            ("huge unsigned", (v, np.full((1, 3), 2**63, dtype=np.uint64)), ValueError,
             "beyond the 4 vertices"),
            ("tuple of three", (v, f, f), ValueError, r"must be \(vertices, faces\)"),
        ]
        for name, mesh, error, message in cases:
            calls = {"plan": lambda: self.client.plan(mesh),
                     "evaluate": lambda: self.client.evaluate(mesh, [0, 1, 2])}
            if len(mesh) == 2:
                calls["upload_arrays"] = lambda: self.client.upload_arrays(*mesh)
                calls["validate_mesh"] = lambda: validate_mesh(*mesh)
            for call_name, call in calls.items():
                with self.subTest(name, call=call_name):
                    with self.assertRaisesRegex(error, message):
                        call()
        with self.assertRaisesRegex(ValueError, "format is for paths and bytes"):
            self.client.plan((v, f), format="ply")

    def test_bad_faces_and_points_raise_before_sending(self):
        v, f = tetrahedron()
        with self.assertRaisesRegex(TypeError, "faces must be a 1-D sequence of integers"):
            self.client.evaluate((v, f), [0.0, 1.0, 2.0])
        with self.assertRaisesRegex(TypeError, "initial_faces must be a 1-D sequence"):
            self.client.plan((v, f), initial_faces=np.array([[0, 1, 2]]))
        points = np.eye(3)
        with self.assertRaisesRegex(ValueError, r"positions must have shape \(m, 3\)"):
            self.client.evaluate_points(points[:, :2], points)
        with self.assertRaisesRegex(ValueError, "normals must be finite"):
            self.client.evaluate_points(points, np.full((3, 3), np.nan))
        with self.assertRaisesRegex(ValueError, "3 positions but 2 normals"):
            self.client.evaluate_points(points, points[:2])
        with self.assertRaisesRegex(ValueError, r"center_of_mass must have shape \(m, 3\)"):
            self.client.plan((v, f), parameters={"center_of_mass": (0.0, 1.0)})

    def test_good_arrays_do_reach_the_network(self):
        # The counterpart of the above: valid arrays get as far as the (absent) server.
        with self.assertRaises(GraspdError) as error:
            self.client.plan(tetrahedron())
        self.assertEqual(error.exception.code, "UNAVAILABLE")


if __name__ == "__main__":
    unittest.main(verbosity=2)
