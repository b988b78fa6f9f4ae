// The security flags both daemons share; linked into a binary only when it calls
// DaemonSecurityFromFlags.
#include <string>

#include "absl/flags/flag.h"
#include "rpc/daemon_security.h"

ABSL_FLAG(std::string, tls_cert, "", "PEM certificate chain of the gRPC port; set: TLS");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA certificates; set: mutual TLS, every client presents a certificate it signed");
ABSL_FLAG(std::string, auth_token_file, "",
          "file of bearer tokens, one 'TOKEN' or 'NAME TOKEN' per line; set: every call needs one");
ABSL_FLAG(std::string, metrics_auth_file, "",
          "file holding one 'user:password' line; set: /metrics asks for HTTP basic auth");
ABSL_FLAG(bool, insecure, false,
          "serve on a non-loopback --host without TLS and tokens (or metrics without a password)");

namespace glean::rpc {

DaemonSecurity DaemonSecurityFromFlags() {
  DaemonSecurity s;
  s.tls.cert_file = absl::GetFlag(FLAGS_tls_cert);
  s.tls.key_file = absl::GetFlag(FLAGS_tls_key);
  s.tls.client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  s.tokens.token_file = absl::GetFlag(FLAGS_auth_token_file);
  s.metrics_auth_file = absl::GetFlag(FLAGS_metrics_auth_file);
  s.insecure = absl::GetFlag(FLAGS_insecure);
  return s;
}

}  // namespace glean::rpc
