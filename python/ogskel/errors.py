"""The exceptions ogskel raises besides Python's own (ValueError, TypeError,
FileNotFoundError, TimeoutError, ConnectionError, PermissionError)."""


class CancelledError(Exception):
    """A remote call was cancelled (Client.skeletonize(..., cancel=event))."""


class RemoteError(RuntimeError):
    """The service failed in a way no builtin exception names; `code` is the gRPC
    status code's name (e.g. "INTERNAL")."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code
