// The credentials a daemon's gRPC port listens with: plaintext, TLS, or mutual TLS, from PEM
// files read once at start.
#ifndef GLEAN_RPC_SERVER_TLS_H_
#define GLEAN_RPC_SERVER_TLS_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "grpcpp/security/server_credentials.h"

namespace glean::rpc {

// With cert_file empty the port is plaintext. Paths name PEM files.
struct TlsServerOptions {
  std::string cert_file;       // --tls_cert: the server's certificate chain
  std::string key_file;        // --tls_key: its private key
  std::string client_ca_file;  // --tls_client_ca: set, clients must present a cert it signed

  bool enabled() const { return !cert_file.empty(); }
};

// Insecure credentials without TLS; else SslServerCredentials. INVALID_ARGUMENT naming the flag
// and the path for a missing or unreadable file, one that holds no PEM certificate or key, or a
// key that is not the certificate's; and for a key or client CA without a certificate.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const TlsServerOptions& options);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_SERVER_TLS_H_
