"""Build steps of the graspd client package that pyproject.toml cannot declare.

The protobuf and gRPC stubs are generated from the .proto files every time the package is
built, straight into the built package (graspd_client/_proto/), so they are never committed
and never older than the .proto files they came from. The .proto files are found in, in order:

1. $GRASPD_PROTO_DIR, if set (a folder holding graspd/v1/graspd.proto and
   grpc/health/v1/health.proto);
2. proto/ next to this file: an sdist carries a copy there (see Sdist below);
3. ../../proto from this file: client/python inside a graspd checkout.

The generator is protoc with grpc_python_plugin (Debian's protobuf-compiler and
protobuf-compiler-grpc, which the C++ build uses too), found on PATH or at $GRASPD_PROTOC and
$GRASPD_GRPC_PYTHON_PLUGIN. Its grpc modules import their messages by absolute module name
(``from graspd.v1 import graspd_pb2``); those imports are rewritten to relative ones so that the
stubs live inside graspd_client instead of as top-level packages (a generated top-level ``grpc``
package would shadow the real grpc module).
"""

import os
import pathlib
import re
import shutil
import subprocess
import tempfile

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

HERE = pathlib.Path(__file__).resolve().parent
GRASPD_PROTO = pathlib.Path("graspd", "v1", "graspd.proto")
HEALTH_PROTO = pathlib.Path("grpc", "health", "v1", "health.proto")
# The generated modules, all flat in graspd_client/_proto, and the absolute imports of each
# other that protoc writes into the *_pb2_grpc.py files.
GENERATED = ("graspd_pb2.py", "graspd_pb2.pyi", "graspd_pb2_grpc.py",
             "health_pb2.py", "health_pb2.pyi", "health_pb2_grpc.py")
ABSOLUTE_IMPORT = re.compile(r"^(?:from graspd\.v1 import|import) (graspd_pb2|health_pb2) as ",
                             re.MULTILINE)


def proto_dir():
    """The folder holding graspd/v1/graspd.proto and grpc/health/v1/health.proto."""
    candidates = []
    if os.environ.get("GRASPD_PROTO_DIR"):
        candidates.append(pathlib.Path(os.environ["GRASPD_PROTO_DIR"]))
    candidates += [HERE / "proto", HERE.parent.parent / "proto"]
    for candidate in candidates:
        if (candidate / GRASPD_PROTO).is_file() and (candidate / HEALTH_PROTO).is_file():
            return candidate.resolve()
    raise SystemExit("graspd_client: cannot find graspd/v1/graspd.proto and "
                     "grpc/health/v1/health.proto in any of "
                     + ", ".join(str(c) for c in candidates)
                     + ": build from a graspd checkout or set GRASPD_PROTO_DIR")


def tool(variable, name):
    path = os.environ.get(variable) or shutil.which(name)
    if not path:
        raise SystemExit(f"graspd_client: {name} not found (set ${variable}); on Debian: "
                         "apt-get install protobuf-compiler protobuf-compiler-grpc")
    return path


def generate_stubs(out_dir):
    """Writes the messages (with .pyi type stubs) and gRPC stubs into out_dir, flat."""
    protos = proto_dir()
    protoc = tool("GRASPD_PROTOC", "protoc")
    plugin = tool("GRASPD_GRPC_PYTHON_PLUGIN", "grpc_python_plugin")
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        scratch = pathlib.Path(scratch)
        # graspd.proto by its path under proto/, so its descriptor's name is the one the server
        # reflects ("graspd/v1/graspd.proto"); health.proto from its own folder, as the CMake
        # build generates it (its descriptor is then "health.proto").
        for include, proto in ((protos, GRASPD_PROTO),
                               (protos / HEALTH_PROTO.parent, pathlib.Path(HEALTH_PROTO.name))):
            subprocess.run([protoc, f"--plugin=protoc-gen-grpc_python={plugin}",
                            f"-I{include}", f"--python_out={scratch}", f"--pyi_out={scratch}",
                            f"--grpc_python_out={scratch}", str(include / proto)], check=True)
        for name in GENERATED:
            found = list(scratch.rglob(name))
            if len(found) != 1:
                raise SystemExit(f"graspd_client: protoc wrote {len(found)} files named {name}")
            text = found[0].read_text(encoding="utf-8")
            if name.endswith("_pb2_grpc.py"):
                text, count = ABSOLUTE_IMPORT.subn(r"from . import \1 as ", text)
                if count != 1:
                    raise SystemExit(f"graspd_client: expected one import of the messages in "
                                     f"the generated {name}, rewrote {count}")
            (out_dir / name).write_text(text, encoding="utf-8")
    (out_dir / "__init__.py").write_text(
        f'"""Generated at build time from {GRASPD_PROTO} and {HEALTH_PROTO}; do not edit."""\n',
        encoding="utf-8")


class BuildPy(build_py):
    """build_py, then the stubs into the built graspd_client/_proto."""

    def run(self):
        if getattr(self, "editable_mode", False):
            # An editable install imports graspd_client from the source tree, where no stubs
            # may be written (never committed); the source tree has its own way instead.
            raise SystemExit("graspd_client: editable installs (pip install -e) are not "
                             "supported: install normally, or put client/python and the CMake "
                             "build's stubs (build/client/python/stubs) on PYTHONPATH")
        # A build folder left by an earlier in-tree build may hold modules since removed.
        shutil.rmtree(pathlib.Path(self.build_lib, "graspd_client"), ignore_errors=True)
        super().run()
        generate_stubs(pathlib.Path(self.build_lib, "graspd_client", "_proto"))

    def get_outputs(self, include_bytecode=True):
        generated = [str(pathlib.Path(self.build_lib, "graspd_client", "_proto", name))
                     for name in ("__init__.py", *GENERATED)]
        return super().get_outputs(include_bytecode) + generated


class Sdist(sdist):
    """sdist with a copy of the .proto files in proto/, where the build then finds them."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        protos = proto_dir()
        for proto in (GRASPD_PROTO, HEALTH_PROTO):
            target = pathlib.Path(base_dir, "proto", proto)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(protos / proto, target)


setup(cmdclass={"build_py": BuildPy, "sdist": Sdist})
