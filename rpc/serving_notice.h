// What a daemon tells the world once it serves: a line on stderr and, when asked, a port file
// that scripts and tests read to find the ports chosen for port 0.
#ifndef GLEAN_RPC_SERVING_NOTICE_H_
#define GLEAN_RPC_SERVING_NOTICE_H_

#include <string>

#include "absl/status/status.h"

namespace glean::rpc {

struct ServingNotice {
  std::string program;          // "glean-server"
  std::string version;          // GLEAN_VERSION
  std::string host;             // what the gRPC server listens on
  int grpc_port = 0;            // the bound ports
  std::string metrics_address;  // host:port as configured
  int metrics_port = 0;
  std::string port_file;  // "": none
};

// Writes "grpc_port=N\nmetrics_port=N\n" to `path` atomically (temp file, fsync, rename).
absl::Status WritePortFile(const std::string& path, int grpc_port, int metrics_port);

// Prints "<program> <version>: serving <host>:<port>, metrics on http://<host>:<port>/metrics"
// on stderr, then writes the port file if there is one; its error is prefixed "port_file: ".
absl::Status AnnounceServing(const ServingNotice& notice);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_SERVING_NOTICE_H_
