// What guards a daemon's ports (TLS, tokens, the metrics password) and the rule that keeps an
// unguarded daemon on loopback.
#ifndef GLEAN_RPC_DAEMON_SECURITY_H_
#define GLEAN_RPC_DAEMON_SECURITY_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "rpc/auth.h"
#include "rpc/server_tls.h"

namespace glean::rpc {

// The flags that set it: rpc/daemon_flags.h.
struct DaemonSecurity {
  TlsServerOptions tls;
  TokenAuthOptions tokens;
  std::string metrics_auth_file;  // --metrics_auth_file: a "user:password" line; empty: none
  bool insecure = false;          // --insecure: serve beyond loopback unguarded
};

// True for a host that only this machine reaches: 127.x.y.z, ::1 (bracketed or not), localhost.
bool IsLoopbackHost(absl::string_view host);

// OK when the gRPC host is loopback or guarded by both TLS and a token file (tokens on), and the
// metrics address is loopback or has a password. Otherwise INVALID_ARGUMENT saying what is missing;
// with `insecure` OK after a WARNING log line instead.
absl::Status CheckExposure(absl::string_view host, absl::string_view metrics_address,
                           const DaemonSecurity& security);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_DAEMON_SECURITY_H_
