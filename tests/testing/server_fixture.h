// glean-server as an operator runs it, for the tests that drive it over gRPC: the ServerTest
// fixture starts the real daemon on 127.0.0.1 over a repository of its own, and a plan runs either
// to its end (RunPlan) or on a thread of its own (BackgroundPlan). Needs GLEAN_BIN_DIR and
// GLEAN_SOURCE_DIR; the test links glean::grpc_services and glean::model_io.
#ifndef GLEAN_TESTS_TESTING_SERVER_FIXTURE_H_
#define GLEAN_TESTS_TESTING_SERVER_FIXTURE_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "base/atomic_file.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/eigen_types.h"
#include "models/io/model_file.h"
#include "models/model.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/temp_dir.h"

namespace glean::testing {

// The daemon under test, the shipped strong and weak models, and a 2D test sequence.
inline const std::string kServer = GLEAN_BIN_DIR "/glean-server";
inline const std::string kStrong = GLEAN_SOURCE_DIR "/model_repository/branching_strong/1/model.pb";
inline const std::string kWeak = GLEAN_SOURCE_DIR "/model_repository/branching_weak/1/model.pb";
inline const std::string kTest =
    GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_0_softmax10.csv";

// Copies file `from` to `to`, making the directories on the way.
inline void CopyFile(const std::string& from, const std::string& to) {
  const size_t slash = to.rfind('/');
  ASSERT_TRUE(MakeDirectories(to.substr(0, slash)).ok());
  absl::StatusOr<std::string> bytes = ReadFile(from);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  ASSERT_TRUE(WriteFileAtomically(to, *bytes).ok());
}

// A Plan stream read to its end: every event, then the status it ended with.
struct PlanStream {
  std::vector<v1::PlanEvent> events;
  grpc::Status status;
  int progress() const {
    int n = 0;
    for (const auto& e : events) n += e.has_progress();
    return n;
  }
};

// A temporary directory holding a model repository with branching_strong as branching/1, the
// model read back and the first test sequence's start and goal. Start() runs glean-server on that
// repository (without polling unless the test sets own_poll_interval_) and opens the Planner and
// PlannerAdmin stubs on one channel to it.
class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("server_test_");
    CopyFile(kStrong, dir_ + "/repo/branching/1/model.pb");
    absl::StatusOr<models::Model> model = models::ReadModelFile(kStrong);
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = *std::move(model);
    absl::StatusOr<models::Dataset> test =
        models::LoadDataset(kTest, model_.spec.codec, model_.spec.timesteps);
    ASSERT_TRUE(test.ok()) << test.status();
    const models::Trajectory& t = test->raw[0];
    initial_ = {t(0, 0), t(0, 1)};
    goal_ = {t(t.rows() - 1, 0), t(t.rows() - 1, 1)};
  }

  void Start(std::vector<std::string> flags = {}) {
    flags.push_back("--model_repository=" + dir_ + "/repo");
    if (!own_poll_interval_) flags.push_back("--poll_interval=0");
    daemon_ = std::make_unique<DaemonProcess>(kServer, flags, dir_);
    ASSERT_TRUE(daemon_->ok()) << daemon_->log();
    channel_ = grpc::CreateChannel(daemon_->address(), grpc::InsecureChannelCredentials());
    stub_ = v1::Planner::NewStub(channel_);
    admin_ = v1::PlannerAdmin::NewStub(channel_);
  }

  v1::PlanRequest Request(int iterations, int candidates, uint64_t seed = 0) const {
    v1::PlanRequest r;
    r.set_model("branching");
    for (double v : initial_) r.add_initial(v);
    for (double v : goal_) r.add_goal(v);
    r.mutable_options()->set_iterations(iterations);
    r.mutable_options()->set_candidates(candidates);
    r.mutable_options()->set_seed(seed);
    return r;
  }

  PlanStream RunPlan(const v1::PlanRequest& request,
                     std::chrono::milliseconds deadline = std::chrono::milliseconds(60000),
                     const std::string& token = "") {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + deadline);
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    PlanStream out;
    auto reader = stub_->Plan(&context, request);
    v1::PlanEvent event;
    while (reader->Read(&event)) out.events.push_back(event);
    out.status = reader->Finish();
    return out;
  }

  grpc::StatusCode PlanStatus(const v1::PlanRequest& request) {
    return RunPlan(request).status.error_code();
  }

  std::string PlanError(const v1::PlanRequest& request) {
    return RunPlan(request).status.error_message();
  }

  grpc::health::v1::HealthCheckResponse::ServingStatus Health() {
    auto health = grpc::health::v1::Health::NewStub(channel_);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(5000));
    grpc::health::v1::HealthCheckResponse response;
    grpc::Status s = health->Check(&context, grpc::health::v1::HealthCheckRequest(), &response);
    if (!s.ok()) return grpc::health::v1::HealthCheckResponse::UNKNOWN;
    return response.status();
  }

  std::string dir_;
  bool own_poll_interval_ = false;  // the test sets its own --poll_interval
  models::Model model_;
  std::vector<double> initial_, goal_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Planner::Stub> stub_;
  std::unique_ptr<v1::PlannerAdmin::Stub> admin_;
};

// A long-running plan on its own thread, started and stopped by the test.
class BackgroundPlan {
 public:
  BackgroundPlan(v1::Planner::Stub* stub, const v1::PlanRequest& request,
                 const std::string& token = "") {
    if (!token.empty()) context_.AddMetadata("authorization", "Bearer " + token);
    thread_ = std::thread([this, stub, request] {
      auto reader = stub->Plan(&context_, request);
      v1::PlanEvent event;
      while (reader->Read(&event)) {
        if (event.has_accepted()) {
          absl::MutexLock lock(&mu_);
          accepted_ = event.accepted();
        }
        if (event.has_progress()) progress_.fetch_add(1);
        if (event.has_result()) {
          absl::MutexLock lock(&mu_);
          result_ = event.result();
        }
      }
      grpc::Status status = reader->Finish();
      absl::MutexLock lock(&mu_);
      status_ = status;
      done_ = true;
    });
  }
  ~BackgroundPlan() {
    context_.TryCancel();
    thread_.join();
  }
  // Waits (at most 30 s) for the first progress message.
  bool WaitRunning() {
    for (int i = 0; i < 3000 && progress_.load() == 0 && !done(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return progress_.load() > 0;
  }
  bool WaitAccepted() {
    for (int i = 0; i < 3000 && accepted().plan_id().empty() && !done(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return !accepted().plan_id().empty();
  }
  grpc::Status Wait() {
    thread_.join();
    thread_ = std::thread([] {});
    absl::MutexLock lock(&mu_);
    return status_;
  }
  void Cancel() { context_.TryCancel(); }
  bool done() {
    absl::MutexLock lock(&mu_);
    return done_;
  }
  v1::PlanAccepted accepted() {
    absl::MutexLock lock(&mu_);
    return accepted_;
  }
  v1::PlanResult result() {
    absl::MutexLock lock(&mu_);
    return result_;
  }

 private:
  grpc::ClientContext context_;
  std::thread thread_;
  std::atomic<int> progress_{0};
  absl::Mutex mu_;
  v1::PlanAccepted accepted_ ABSL_GUARDED_BY(mu_);
  v1::PlanResult result_ ABSL_GUARDED_BY(mu_);
  grpc::Status status_ ABSL_GUARDED_BY(mu_);
  bool done_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_SERVER_FIXTURE_H_
