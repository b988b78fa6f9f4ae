// The command-line flags both daemons share (CLI11): where a daemon listens and announces itself,
// and what guards its ports.
#ifndef GLEAN_RPC_DAEMON_FLAGS_H_
#define GLEAN_RPC_DAEMON_FLAGS_H_

#include "CLI/CLI.hpp"
#include "rpc/daemon_ports.h"

namespace glean::rpc {

// Adds --host, --port, --metrics_address and --port_file (help group "Ports"), and --tls_cert,
// --tls_key, --tls_client_ca, --auth_token_file, --metrics_auth_file and --insecure (group
// "Security") to `app`, bound to *ports (which must outlive the parse); its values are the
// defaults the help shows. A daemon with admin calls adds --admin_token_file itself.
void AddDaemonFlags(CLI::App* app, DaemonPortsOptions* ports);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_DAEMON_FLAGS_H_
