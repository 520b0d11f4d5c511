"""Python client of graspd, the point-contact grasp planning service.

The generated stubs (``graspd.v1.graspd_pb2`` and ``health_pb2``) must be on
``sys.path``; see client/python/README.md.
"""

from graspd_client.client import (GraspdClient, PlanOutcome, UploadResult, init_name,
                                  read_token_file)
from graspd_client.errors import GraspdError

__all__ = ["GraspdClient", "GraspdError", "PlanOutcome", "UploadResult", "init_name",
           "read_token_file"]
