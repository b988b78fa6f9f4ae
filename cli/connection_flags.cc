#include "cli/connection_flags.h"

#include "absl/strings/str_cat.h"

namespace glean::cli {

void AddConnectionFlags(CLI::App* app, ConnectionFlags* flags) {
  app->add_option("--tls_ca", flags->tls_ca,
                  "PEM roots the daemon's certificate must chain to; given, the connection is TLS")
      ->group("Connection");
  app->add_option("--tls_cert", flags->tls_cert,
                  "PEM client certificate chain, for mutual TLS (with --tls_key)")
      ->group("Connection");
  app->add_option("--tls_key", flags->tls_key, "PEM private key of --tls_cert")
      ->group("Connection");
  app->add_option("--tls_server_name", flags->tls_server_name,
                  "the name the daemon's certificate must carry (default: the address's host)")
      ->group("Connection");
  app->add_option("--token_file", flags->token_file,
                  "file whose first line that is neither empty nor a '#' comment is the bearer "
                  "token sent with every call")
      ->group("Connection");
}

absl::StatusOr<client::ConnectionOptions> MakeConnectionOptions(const ConnectionFlags& flags) {
  if (flags.tls_cert.empty() != flags.tls_key.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("--tls_cert = '", flags.tls_cert,
                                                   "', --tls_key = '", flags.tls_key,
                                                   "'; mutual TLS needs both"));
  }
  if (flags.tls_ca.empty() && (!flags.tls_cert.empty() || !flags.tls_server_name.empty())) {
    return absl::InvalidArgumentError(
        "--tls_cert, --tls_key and --tls_server_name need --tls_ca (the roots to check the "
        "daemon against)");
  }
  client::ConnectionOptions options;
  options.tls.ca_file = flags.tls_ca;
  options.tls.cert_file = flags.tls_cert;
  options.tls.key_file = flags.tls_key;
  options.tls.server_name = flags.tls_server_name;
  if (!flags.token_file.empty()) {
    absl::StatusOr<std::string> token = client::ReadTokenFile(flags.token_file);
    if (!token.ok()) {
      return absl::Status(token.status().code(),
                          absl::StrCat("--token_file: ", token.status().message()));
    }
    options.token = *std::move(token);
  }
  return options;
}

}  // namespace glean::cli
