#include "rpc/daemon_flags.h"

namespace glean::rpc {

void AddDaemonFlags(CLI::App* app, DaemonPortsOptions* ports) {
  const char* kPorts = "Ports";
  app->add_option("--host", ports->host,
                  "address the gRPC port listens on; beyond loopback it needs TLS and tokens")
      ->capture_default_str()
      ->group(kPorts);
  app->add_option("--port", ports->port, "gRPC port (0: any free port)")
      ->capture_default_str()
      ->group(kPorts);
  app->add_option("--metrics_address", ports->metrics_address,
                  "host:port of the Prometheus /metrics endpoint (port 0: any free port)")
      ->capture_default_str()
      ->group(kPorts);
  app->add_option("--port_file", ports->port_file,
                  "once serving, write 'grpc_port=N' and 'metrics_port=N' lines to this file")
      ->group(kPorts);

  const char* kSecurity = "Security";
  DaemonSecurity& s = ports->security;
  app->add_option("--tls_cert", s.tls.cert_file, "PEM certificate chain of the gRPC port; set: TLS")
      ->group(kSecurity);
  app->add_option("--tls_key", s.tls.key_file, "PEM private key of --tls_cert")->group(kSecurity);
  app->add_option(
         "--tls_client_ca", s.tls.client_ca_file,
         "PEM CA certificates; set: mutual TLS, every client presents a certificate it signed")
      ->group(kSecurity);
  app->add_option(
         "--auth_token_file", s.tokens.token_file,
         "file of bearer tokens, one 'TOKEN' or 'NAME TOKEN' per line; set: every call needs one")
      ->group(kSecurity);
  app->add_option("--metrics_auth_file", s.metrics_auth_file,
                  "file holding one 'user:password' line; set: /metrics asks for HTTP basic auth")
      ->group(kSecurity);
  app->add_flag(
         "--insecure", s.insecure,
         "serve on a non-loopback --host without TLS and tokens (or metrics without a password)")
      ->group(kSecurity);
}

}  // namespace glean::rpc
