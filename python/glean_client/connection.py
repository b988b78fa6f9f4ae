"""What Planner and Simulator share: one channel, the call metadata, and closing."""

from glean_client.channel import call_metadata, open_channel


class Connection:
    """One channel to a daemon and the stub of its service, owned by this object; close() (or
    `with`) releases them. A subclass names its stub class in STUB.

    target: 'host:port' or 'dns:///name:port'. ca_file makes the channel TLS, cert_file and
    key_file add a client certificate, token is sent as a bearer token (channel.py);
    timeout_s is every call's deadline unless the call gives one; channel_options are gRPC
    channel arguments. Calls may be made from several threads at once (grpc channels are
    thread-safe).
    """

    STUB = None
    DEFAULT_TIMEOUT_S = 60.0

    def __init__(self, target, ca_file=None, cert_file=None, key_file=None, token=None,
                 timeout_s=None, channel_options=()):
        self.target = target
        self.timeout_s = self.DEFAULT_TIMEOUT_S if timeout_s is None else timeout_s
        self._metadata = call_metadata(token)
        self._channel = open_channel(target, ca_file, cert_file, key_file, channel_options)
        self._stub = self.STUB(self._channel)

    def _call_options(self, timeout_s=None):
        return {'timeout': self.timeout_s if timeout_s is None else timeout_s,
                'metadata': self._metadata}

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
