"""The generated protobuf and gRPC modules, wherever this copy of graspd_client finds them.

An installed package (pip install ./client/python) carries them in graspd_client._proto,
generated from proto/ when it was built. The source tree (client/python on PYTHONPATH) has no
generated code; it then uses the CMake build's stubs (target graspd_python_stubs), which must
be on PYTHONPATH too: build/client/python/stubs.
"""

import importlib.util

if importlib.util.find_spec("graspd_client._proto") is not None:
    from graspd_client._proto import graspd_pb2, graspd_pb2_grpc, health_pb2, health_pb2_grpc
else:
    try:
        from graspd.v1 import graspd_pb2, graspd_pb2_grpc
        import health_pb2
        import health_pb2_grpc
    except ImportError as error:
        raise ImportError(
            "graspd_client has no generated stubs: install the package (pip install "
            "--no-build-isolation ./client/python) or put the CMake build's stubs on "
            "PYTHONPATH (build/client/python/stubs; see client/python/README.md)") from error

__all__ = ["graspd_pb2", "graspd_pb2_grpc", "health_pb2", "health_pb2_grpc"]
