"""Python client of graspd, the point-contact grasp planning service.

``pip install --no-build-isolation ./client/python`` builds the package with its protobuf
and gRPC stubs generated from proto/ (``graspd_client.graspd_pb2`` is the generated
graspd.v1 module). Run from the source tree instead, it needs the CMake build's stubs on
``sys.path`` (build/client/python/stubs); see client/python/README.md.
"""

from graspd_client._stubs import graspd_pb2
from graspd_client.arrays import (GraspArrays, MeshArrays, encode_obj, grasp_arrays,
                                  validate_mesh)
from graspd_client.client import (GraspdClient, PlanOutcome, UploadResult, init_name,
                                  read_token_file)
from graspd_client.errors import GraspdError

__all__ = ["GraspArrays", "GraspdClient", "GraspdError", "MeshArrays", "PlanOutcome",
           "UploadResult", "encode_obj", "grasp_arrays", "graspd_pb2", "init_name",
           "read_token_file", "validate_mesh"]
