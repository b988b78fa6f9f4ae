// `glean plan --server HOST:PORT --model NAME`: plans with a model served by glean-server,
// through the client library.
#ifndef GLEAN_CLI_REMOTE_PLAN_BACKEND_H_
#define GLEAN_CLI_REMOTE_PLAN_BACKEND_H_

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "cli/plan_backend.h"
#include "client/planner_client.h"

namespace glean::cli {

// Owns its connection to the server; not thread-safe.
class RemotePlanBackend : public PlanBackend {
 public:
  // `version` 0: the highest the server holds. `connection` (TLS, token) with its deadline
  // bounds every call.
  static absl::StatusOr<std::unique_ptr<RemotePlanBackend>> Connect(
      const std::string& server, const std::string& model, int64_t version,
      const client::ConnectionOptions& connection);

  const client::ModelInfo& model() const override { return info_; }
  // Says on stderr which plan the server accepted, and where it stands in the queue.
  absl::StatusOr<client::PlanResult> Plan(const client::PlanRequest& request,
                                          const client::ProgressCallback& progress) override;
  std::string Summary(const client::PlanRequest& request,
                      const client::PlanResult& result) const override;

 private:
  RemotePlanBackend(std::string server, std::unique_ptr<client::Planner> planner,
                    client::ModelInfo info);

  const std::string server_;
  const std::unique_ptr<client::Planner> planner_;
  const client::ModelInfo info_;
};

}  // namespace glean::cli

#endif  // GLEAN_CLI_REMOTE_PLAN_BACKEND_H_
