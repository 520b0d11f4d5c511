"""The one exception the graspd client raises for failed calls."""

import grpc


class GraspdError(Exception):
    """A graspd call failed.

    ``code`` is the gRPC status code name (for example ``"INVALID_ARGUMENT"``
    or ``"NOT_FOUND"``); ``message`` is the server's explanation.
    """

    def __init__(self, code: str, message: str) -> None:
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message

    @classmethod
    def from_rpc_error(cls, error: grpc.RpcError) -> "GraspdError":
        """Wraps the ``grpc.RpcError`` a stub raised."""
        return cls(error.code().name, error.details() or "")
