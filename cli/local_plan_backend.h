// `glean plan --model FILE`: plans with a model file in this process (models::Plan).
#ifndef GLEAN_CLI_LOCAL_PLAN_BACKEND_H_
#define GLEAN_CLI_LOCAL_PLAN_BACKEND_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "cli/plan_backend.h"
#include "client/planner_client.h"
#include "models/model.h"
#include "models/plan_options_request.h"

namespace glean::cli {

// The client's plan options in the models' terms by way of the wire, through the conversions a
// served plan takes: the client library's to glean.v1.PlanOptions (client::SerializePlanOptions)
// and the server's from it (server::PlanOptionsFromProto). What a local plan resolves and checks
// (tests/plan_options_paths_test.cc holds the two roads to one result for every field).
models::PlanOptionsRequest PlanOptionsToModels(const client::PlanOptions& options);

// Owns the model read from the file; not thread-safe.
class LocalPlanBackend : public PlanBackend {
 public:
  // `threads`: planning threads, 0 for every core; results do not depend on it.
  static absl::StatusOr<std::unique_ptr<LocalPlanBackend>> Open(const std::string& model_path,
                                                                int threads);

  const client::ModelInfo& model() const override { return info_; }
  absl::StatusOr<client::PlanResult> Plan(const client::PlanRequest& request,
                                          const client::ProgressCallback& progress) override;
  std::string Summary(const client::PlanRequest& request,
                      const client::PlanResult& result) const override;

 private:
  LocalPlanBackend(models::Model model, int threads);

  const models::Model model_;
  const int threads_;
  client::ModelInfo info_;
};

}  // namespace glean::cli

#endif  // GLEAN_CLI_LOCAL_PLAN_BACKEND_H_
