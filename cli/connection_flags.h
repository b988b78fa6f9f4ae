// The TLS and token flags of the subcommands that talk to a daemon (plan --server, experiment
// arm, health), and the client::ConnectionOptions they make.
#ifndef GLEAN_CLI_CONNECTION_FLAGS_H_
#define GLEAN_CLI_CONNECTION_FLAGS_H_

#include <string>

#include "CLI/CLI.hpp"
#include "absl/status/statusor.h"
#include "client/planner_client.h"

namespace glean::cli {

struct ConnectionFlags {
  std::string tls_ca;
  std::string tls_cert;
  std::string tls_key;
  std::string tls_server_name;
  std::string token_file;
};

// Adds --tls_ca, --tls_cert, --tls_key, --tls_server_name and --token_file to `app`, bound to
// *flags (which must outlive the parse).
void AddConnectionFlags(CLI::App* app, ConnectionFlags* flags);

// The options for `flags`: TLS when --tls_ca is given, the token read from --token_file.
// INVALID_ARGUMENT naming the flag for a client certificate without its key (or the other way)
// or TLS settings without --tls_ca; the token file's error when it cannot be read.
absl::StatusOr<client::ConnectionOptions> MakeConnectionOptions(const ConnectionFlags& flags);

}  // namespace glean::cli

#endif  // GLEAN_CLI_CONNECTION_FLAGS_H_
