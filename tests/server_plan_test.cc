// glean-server's plans, through the generated stubs, the client library and the CLI: a plan over
// gRPC equals the library planner's bit for bit for the same seed, the stream is accepted, then
// progress, then the result, the models are listed and got, and the client library and `glean plan
// --server` plan on it (progress, a stop, a deadline, retries).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/time/time.h"
#include "base/atomic_file.h"
#include "client/planner_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/eigen_types.h"
#include "models/plan.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/server_fixture.h"

namespace glean {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::CopyFile;
using ::glean::testing::kTest;
using ::glean::testing::kWeak;
using ::glean::testing::PlanStream;
using ::glean::testing::RunGlean;
using ::glean::testing::ServerTest;

TEST_F(ServerTest, PlanOverGrpcEqualsTheLibraryPlanner) {
  Start();
  const PlanStream stream = RunPlan(Request(200, 16, 7));
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_TRUE(stream.events.back().has_result());
  const v1::PlanResult& r = stream.events.back().result();

  models::PlanOptions options = models::DefaultPlanOptions(model_);
  options.iterations = 200;
  options.candidates = 16;
  options.seed = 7;
  options.threads = 2;  // the server plans on one thread; the result must not depend on it
  absl::StatusOr<models::PlanResult> local =
      models::Plan(model_, Eigen::Map<const models::VecX<double>>(initial_.data(), 2),
                   Eigen::Map<const models::VecX<double>>(goal_.data(), 2), options);
  ASSERT_TRUE(local.ok()) << local.status();
  ASSERT_EQ(r.plan().steps(), local->plan.rows());
  ASSERT_EQ(r.plan().values_size(), local->plan.size());
  for (int k = 0; k < local->plan.rows(); ++k) {
    for (int d = 0; d < 2; ++d) EXPECT_EQ(r.plan().values(k * 2 + d), local->plan(k, d));
  }
  EXPECT_EQ(r.loss(), local->loss);
  EXPECT_EQ(r.goal_deviation(), local->goal_deviation);
  EXPECT_EQ(r.kld_pq_sum(), local->kld_sum);
  EXPECT_EQ(r.best_candidate(), local->best_candidate);
  EXPECT_EQ(r.iterations(), 200);
  EXPECT_EQ(r.model(), "branching");
  EXPECT_EQ(r.version(), 1);
  EXPECT_EQ(r.seed(), 7u);
  EXPECT_EQ(r.candidates_size(), 16);
  EXPECT_EQ(r.plan().names(0), "x");
  EXPECT_GT(r.wall_time_s(), 0);

  // Held frames reach the planner too.
  v1::PlanRequest held_request = Request(200, 16, 7);
  held_request.mutable_options()->set_hold_frames(6);
  held_request.mutable_options()->add_hold_dims(1);
  const PlanStream held = RunPlan(held_request);
  ASSERT_TRUE(held.status.ok()) << held.status.error_message();
  options.hold_frames = 6;
  options.hold_dims = {1};
  absl::StatusOr<models::PlanResult> held_local =
      models::Plan(model_, Eigen::Map<const models::VecX<double>>(initial_.data(), 2),
                   Eigen::Map<const models::VecX<double>>(goal_.data(), 2), options);
  ASSERT_TRUE(held_local.ok()) << held_local.status();
  const v1::PlanResult& h = held.events.back().result();
  EXPECT_EQ(h.loss(), held_local->loss);
  EXPECT_NE(h.loss(), r.loss());
  for (int k = 0; k < held_local->plan.rows(); ++k) {
    for (int d = 0; d < 2; ++d) EXPECT_EQ(h.plan().values(k * 2 + d), held_local->plan(k, d));
  }
}

TEST_F(ServerTest, StreamIsAcceptedThenProgressThenResult) {
  Start();
  v1::PlanRequest request = Request(100, 8, 1);
  request.mutable_options()->set_progress_interval(25);
  request.mutable_options()->set_include_best_plan(true);
  const PlanStream stream = RunPlan(request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.events.size(), 6u);  // accepted, 4 progress, result
  ASSERT_TRUE(stream.events[0].has_accepted());
  EXPECT_FALSE(stream.events[0].accepted().plan_id().empty());
  EXPECT_EQ(stream.events[0].accepted().queue_position(), 0);
  for (int i = 1; i <= 4; ++i) {
    ASSERT_TRUE(stream.events[i].has_progress());
    EXPECT_EQ(stream.events[i].progress().iteration(), 25 * i);
    EXPECT_EQ(stream.events[i].progress().best_plan().values_size(), 30 * 2);
    EXPECT_LE(stream.events[i].progress().best_loss(), stream.events[i].progress().mean_loss());
  }
  ASSERT_TRUE(stream.events[5].has_result());
  EXPECT_EQ(stream.events[5].result().plan_id(), stream.events[0].accepted().plan_id());

  // Carrying plans in progress does not change the plan.
  request.mutable_options()->set_include_best_plan(false);
  const PlanStream plain = RunPlan(request);
  ASSERT_TRUE(plain.status.ok());
  const auto& a = plain.events.back().result().plan().values();
  const auto& b = stream.events.back().result().plan().values();
  EXPECT_EQ(std::vector<double>(a.begin(), a.end()), std::vector<double>(b.begin(), b.end()));
  EXPECT_FALSE(plain.events[1].progress().has_best_plan());
}

TEST_F(ServerTest, ListAndGetModels) {
  CopyFile(kWeak, dir_ + "/repo/branching/2/model.pb");
  Start();
  grpc::ClientContext c1;
  v1::ListModelsResponse list;
  ASSERT_TRUE(stub_->ListModels(&c1, v1::ListModelsRequest(), &list).ok());
  ASSERT_EQ(list.models_size(), 1);
  const v1::ModelInfo& m = list.models(0);
  EXPECT_EQ(m.name(), "branching");
  EXPECT_EQ(m.version(), 2);
  EXPECT_EQ(std::vector<int64_t>(m.versions().begin(), m.versions().end()),
            (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(m.kind(), v1::MODEL_KIND_GLEAN);
  EXPECT_EQ(m.architecture().timesteps(), 30);
  ASSERT_EQ(m.architecture().dims_size(), 2);
  EXPECT_EQ(m.architecture().dims(1).name(), "y");
  EXPECT_EQ(m.goal_dims_size(), 2);
  EXPECT_EQ(m.plan_defaults().iterations(), 500);
  EXPECT_EQ(m.provenance().epochs(), 50000);

  grpc::ClientContext c2;
  v1::GetModelRequest get;
  get.set_name("branching");
  get.set_version(1);
  v1::ModelInfo one;
  ASSERT_TRUE(stub_->GetModel(&c2, get, &one).ok());
  EXPECT_EQ(one.version(), 1);
  EXPECT_NE(one.provenance().dataset_digest(), "");

  grpc::ClientContext c3;
  get.set_version(9);
  grpc::Status missing = stub_->GetModel(&c3, get, &one);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(absl::StrContains(missing.error_message(), "no version 9"));
  grpc::ClientContext c4;
  get.set_name("nope");
  EXPECT_EQ(stub_->GetModel(&c4, get, &one).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServerTest, ClientLibraryPlansWithProgressAndStops) {
  Start();
  absl::StatusOr<std::unique_ptr<client::Planner>> planner =
      client::Planner::Connect(daemon_->address());
  ASSERT_TRUE(planner.ok());
  absl::StatusOr<std::vector<client::ModelInfo>> models = (*planner)->ListModels();
  ASSERT_TRUE(models.ok()) << models.status();
  ASSERT_EQ(models->size(), 1u);
  EXPECT_EQ((*models)[0].dims[0].name, "x");

  client::PlanRequest request;
  request.model = "branching";
  request.initial = initial_;
  request.goal = goal_;
  request.options.iterations = 100;
  request.options.candidates = 8;
  request.options.seed = 3;
  int progress = 0, last_iteration = 0;
  std::string plan_id;
  absl::StatusOr<client::PlanResult> result = (*planner)->Plan(
      request,
      [&](const client::PlanProgress& p) {
        last_iteration = p.iteration;
        return ++progress > 0;
      },
      [&](const client::PlanAccepted& a) { plan_id = a.plan_id; });
  ASSERT_TRUE(result.ok()) << result.status();
  // One report per 10 iterations; a reader slower than the plan (a busy machine) gets some of
  // them coalesced into the newest, so it sees at most 10 and always the last.
  EXPECT_GE(progress, 1);
  EXPECT_LE(progress, 10);
  EXPECT_EQ(last_iteration, 100);
  EXPECT_EQ(result->plan_id, plan_id);
  EXPECT_EQ(result->plan.steps, 30);
  EXPECT_EQ(result->plan.dims(), 2);

  // A callback that says stop cancels the plan.
  request.options.iterations = 20000;
  request.options.candidates = 60;
  absl::StatusOr<client::PlanResult> stopped =
      (*planner)->Plan(request, [](const client::PlanProgress& p) { return p.iteration < 30; });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);

  // A per-call deadline.
  request.deadline = absl::Milliseconds(200);
  EXPECT_EQ((*planner)->Plan(request).status().code(), absl::StatusCode::kDeadlineExceeded);
}

TEST(ClientLibraryTest, RetriesUnavailableThenGivesUp) {
  client::ConnectionOptions options;
  options.max_attempts = 3;
  options.initial_backoff = absl::Milliseconds(20);
  options.deadline = absl::Seconds(2);
  // Port 1 on loopback: nothing listens there.
  absl::StatusOr<std::unique_ptr<client::Planner>> planner =
      client::Planner::Connect("127.0.0.1:1", options);
  ASSERT_TRUE(planner.ok());
  EXPECT_EQ((*planner)->ListModels().status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(ServerTest, CliPlansOnTheServerAndWritesCsvJsonAndSvg) {
  Start();
  const std::string out = dir_ + "/out/plan.csv";
  const std::string log = dir_ + "/glean.log";
  ASSERT_EQ(RunGlean({"plan", "--server", daemon_->address(), "--model", "branching", "--init",
                      kTest, "--goal", kTest, "--iterations", "60", "--candidates", "8", "--seed",
                      "2", "--out", out},
                     log),
            0)
      << ReadFile(log).value_or("");
  absl::StatusOr<models::Dataset> plan =
      models::LoadDataset(out, model_.spec.codec, model_.spec.timesteps);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->raw[0].rows(), 30);
  const std::string json = ReadFile(dir_ + "/out/plan.json").value_or("");
  EXPECT_TRUE(absl::StrContains(json, "\"model\": \"branching\""));
  EXPECT_TRUE(absl::StrContains(json, "\"iterations\": 60"));
  EXPECT_TRUE(absl::StartsWith(ReadFile(dir_ + "/out/plan.svg").value_or(""), "<svg"));
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "accepted by"));

  // An unknown model is a clear error and exit code 1.
  EXPECT_EQ(RunGlean({"plan", "--server", daemon_->address(), "--model", "nope", "--init", kTest,
                      "--goal", kTest},
                     log),
            1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "no model named 'nope'"));
}

}  // namespace
}  // namespace glean
