"""A gRPC channel to a glean daemon: plaintext or TLS, with or without a bearer token."""

import grpc


def _read(path):
    if path is None:
        return None
    with open(path, 'rb') as f:
        return f.read()


def open_channel(target, ca_file=None, cert_file=None, key_file=None, options=()):
    """A channel to target ('host:port' or 'dns:///name:port').

    With ca_file the channel is TLS and the server's certificate must chain to it; cert_file and
    key_file (both or neither) add a client certificate for servers that require one. Without
    ca_file the channel is plaintext and cert_file/key_file are refused. options are gRPC channel
    arguments, e.g. (('grpc.lb_policy_name', 'round_robin'),) to spread calls over every address
    a dns:/// target resolves to.
    """
    if (cert_file is None) != (key_file is None):
        raise ValueError('cert_file and key_file: give both or neither (cert_file=%r, key_file=%r)'
                         % (cert_file, key_file))
    if ca_file is None:
        if cert_file is not None:
            raise ValueError('cert_file=%r needs ca_file (a client certificate is only sent '
                             'over TLS)' % cert_file)
        return grpc.insecure_channel(target, options=list(options))
    credentials = grpc.ssl_channel_credentials(root_certificates=_read(ca_file),
                                               private_key=_read(key_file),
                                               certificate_chain=_read(cert_file))
    return grpc.secure_channel(target, credentials, options=list(options))


def call_metadata(token):
    """The metadata every call carries: the bearer token, if any."""
    if not token:
        return ()
    if any(c in token for c in '\r\n'):
        raise ValueError('token: holds a line break; give the token itself, not a file')
    return (('authorization', 'Bearer ' + token),)
