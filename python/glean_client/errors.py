"""The one exception the client raises for a failed call."""

import functools

import grpc


class GleanError(Exception):
    """A call that the daemon (or the channel) ended with a non-OK status.

    code is the gRPC status name ('INVALID_ARGUMENT', 'NOT_FOUND', 'UNAVAILABLE', ...); message
    is the daemon's text, which names the field and the value for a bad request.
    """

    def __init__(self, code, message):
        super().__init__('%s: %s' % (code, message))
        self.code = code
        self.message = message

    @classmethod
    def from_rpc_error(cls, error):
        code = error.code() if hasattr(error, 'code') else grpc.StatusCode.UNKNOWN
        details = error.details() if hasattr(error, 'details') else str(error)
        return cls(code.name, details or '')


def translate_rpc_errors(function):
    """Decorates a method so that grpc.RpcError leaves it as GleanError."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except grpc.RpcError as error:
            raise GleanError.from_rpc_error(error) from None

    return wrapper
