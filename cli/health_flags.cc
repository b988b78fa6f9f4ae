// `glean health ADDR`: a grpc.health.v1 check of a daemon, for container health checks and
// operators. Prints SERVING and exits 0, or prints what it got and exits 1.
#include <cstdio>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "cli/connection_flags.h"
#include "cli/subcommands.h"
#include "client/health_client.h"
#include "flags/flag_types.h"

namespace glean::cli {
namespace {

struct HealthFlags {
  std::string target;
  std::string service;
  absl::Duration timeout = absl::Seconds(5);
  ConnectionFlags connection;
};

int RunHealth(const HealthFlags& f) {
  absl::StatusOr<client::ConnectionOptions> connection = MakeConnectionOptions(f.connection);
  if (!connection.ok()) return Report(connection.status());
  // One attempt within the timeout: a health check reports the daemon as it is now.
  connection->deadline = f.timeout;
  connection->max_attempts = 1;
  absl::StatusOr<client::ServingStatus> status =
      client::CheckHealth(f.target, f.service, *connection);
  if (!status.ok()) {
    std::printf("%s: %s\n", absl::StatusCodeToString(status.status().code()).c_str(),
                std::string(status.status().message()).c_str());
    return 1;
  }
  std::printf("%s\n", client::ServingStatusName(*status));
  return *status == client::ServingStatus::kServing ? 0 : 1;
}

}  // namespace

Subcommand AddHealth(CLI::App* parent) {
  auto f = std::make_shared<HealthFlags>();
  CLI::App* app = parent->add_subcommand(
      "health",
      "Check a glean-server or glean-sim with grpc.health.v1: prints SERVING (exit 0) or the "
      "status it got (exit 1)");
  app->add_option("ADDR", f->target, "the daemon's gRPC address, host:port")->required();
  app->add_option(
      "--service", f->service,
      "the service to check by its full name, e.g. glean.v1.Planner (default: the daemon "
      "as a whole)");
  flags::AddDuration(app, "--timeout", &f->timeout, "how long the check may take");
  AddConnectionFlags(app, &f->connection);
  return {app, [f] { return RunHealth(*f); }};
}

}  // namespace glean::cli
