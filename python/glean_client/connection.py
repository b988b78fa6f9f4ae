"""What Planner and Simulator share: one channel, the call metadata, and closing."""

from glean_client.channel import call_metadata, open_channel


class Connection:
    """One channel to a daemon, owned by this object; close() (or `with`) releases it.

    Calls may be made from several threads at once (grpc channels are thread-safe).
    """

    def __init__(self, target, ca_file=None, cert_file=None, key_file=None, token=None,
                 timeout_s=60.0, channel_options=()):
        self.target = target
        self.timeout_s = timeout_s
        self._metadata = call_metadata(token)
        self._channel = open_channel(target, ca_file, cert_file, key_file, channel_options)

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
