// glean-server's daemon in process, on 127.0.0.1 with a repository in a temporary directory and no
// polling: why a plan stopped as its caller hears it (CancelPlan, the caller's deadline, the
// server's max_plan_time, the drain timeout), a Control session's phases from start to finish,
// the idle timeout, a drain that ends open sessions after their step, and Reload.
#include "server/planner_daemon.h"

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "base/atomic_file.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "tests/testing/shipped_models.h"
#include "tests/testing/temp_dir.h"

namespace glean::server {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::kBranchingIntermediatePath;
using ::glean::testing::MakeTempDir;

// The first and last frames of the 2D task's test 0.
constexpr double kFirst[] = {0.0, 0.0};
constexpr double kGoal[] = {0.09, 0.83};
constexpr auto kLongWait = std::chrono::seconds(60);

std::chrono::system_clock::time_point In(std::chrono::milliseconds ms) {
  return std::chrono::system_clock::now() + ms;
}

using PlanReader = grpc::ClientReader<v1::PlanEvent>;

// Reads until the plan's first progress (at most 1000 events); its id from the accepted event.
bool ReadToFirstProgress(PlanReader& reader, std::string* plan_id) {
  v1::PlanEvent event;
  for (int i = 0; i < 1000 && reader.Read(&event); ++i) {
    if (event.has_accepted()) *plan_id = event.accepted().plan_id();
    if (event.has_progress()) return true;
  }
  return false;
}

class PlannerDaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("planner_daemon_test_");
    ASSERT_TRUE(MakeDirectories(dir_ + "/repo/branching/1").ok());
    absl::StatusOr<std::string> bytes = ReadFile(kBranchingIntermediatePath);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    model_bytes_ = *bytes;
    ASSERT_TRUE(WriteFileAtomically(dir_ + "/repo/branching/1/model.pb", model_bytes_).ok());
    options_.model_repository = dir_ + "/repo";
    options_.ports = rpc::LoopbackPorts(0, "127.0.0.1:0");
    options_.poll_interval = absl::ZeroDuration();
    options_.planner_threads = 1;
  }

  void Start() {
    absl::StatusOr<std::unique_ptr<PlannerDaemon>> daemon = PlannerDaemon::Start(options_);
    ASSERT_TRUE(daemon.ok()) << daemon.status();
    daemon_ = *std::move(daemon);
    stub_ = v1::Planner::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(daemon_->ports().grpc_port()),
                            grpc::InsecureChannelCredentials()));
  }

  void TearDown() override {
    stub_.reset();  // its idle connection would hold the server's Shutdown to its grace period
    if (daemon_) daemon_->Shutdown();
  }

  // A plan of `iterations` x `candidates` that reports its progress every iteration.
  static v1::PlanRequest Request(int iterations, int candidates) {
    v1::PlanRequest r;
    r.set_model("branching");
    for (double v : kFirst) r.add_initial(v);
    for (double v : kGoal) r.add_goal(v);
    r.mutable_options()->set_iterations(iterations);
    r.mutable_options()->set_candidates(candidates);
    r.mutable_options()->set_progress_interval(1);
    return r;
  }

  // A plan of minutes, read up to its first progress (so it is running); null if none came.
  std::unique_ptr<PlanReader> StartLongPlan(grpc::ClientContext* context, std::string* plan_id) {
    context->set_deadline(In(std::chrono::milliseconds(60000)));
    std::unique_ptr<PlanReader> reader = stub_->Plan(context, Request(20000, 60));
    if (!ReadToFirstProgress(*reader, plan_id)) return nullptr;
    return reader;
  }

  static v1::ControlRequest StartRequest(int iterations) {
    v1::ControlRequest r;
    v1::ControlStart* s = r.mutable_start();
    s->set_model("branching");
    for (double v : kFirst) s->add_first_frame(v);
    for (double v : kGoal) s->add_goal(v);
    s->mutable_options()->set_iterations(iterations);
    s->mutable_options()->set_candidates(4);
    s->set_step_iterations(2);
    return r;
  }

  static v1::ControlRequest Observation(int frame, const v1::ControlStep& step) {
    v1::ControlRequest r;
    r.mutable_observation()->set_frame(frame);
    for (int j = 0; j < step.commands().names_size(); ++j) {
      r.mutable_observation()->add_values(step.commands().values(j));
    }
    return r;
  }

  std::string dir_;
  std::string model_bytes_;
  DaemonOptions options_;
  std::unique_ptr<PlannerDaemon> daemon_;
  std::unique_ptr<v1::Planner::Stub> stub_;
};

using ControlStream = grpc::ClientReaderWriter<v1::ControlRequest, v1::ControlResponse>;

// Reads what is left of a stream and its status.
grpc::Status Drain(PlanReader& reader) {
  v1::PlanEvent event;
  while (reader.Read(&event)) {
  }
  return reader.Finish();
}

::testing::AssertionResult EndedWith(const grpc::Status& status, grpc::StatusCode code,
                                     const std::string& words) {
  if (status.error_code() != code || !absl::StrContains(status.error_message(), words)) {
    return ::testing::AssertionFailure()
           << "ended " << status.error_code() << " '" << status.error_message() << "'; want "
           << code << " '" << words << "'";
  }
  return ::testing::AssertionSuccess();
}

TEST_F(PlannerDaemonTest, APlanStoppedByCancelPlanSaysSoAndTheIteration) {
  Start();
  grpc::ClientContext context;
  std::string plan_id;
  std::unique_ptr<PlanReader> reader = StartLongPlan(&context, &plan_id);
  ASSERT_NE(reader, nullptr) << "no progress";
  grpc::ClientContext cancel_context;
  v1::CancelPlanRequest cancel;
  cancel.set_plan_id(plan_id);
  v1::CancelPlanResponse response;
  ASSERT_TRUE(stub_->CancelPlan(&cancel_context, cancel, &response).ok());
  EXPECT_TRUE(EndedWith(Drain(*reader), grpc::StatusCode::CANCELLED,
                        "plan " + plan_id + " was cancelled by CancelPlan after iteration "));
}

TEST_F(PlannerDaemonTest, APlanPastItsCallersDeadlineEndsDeadlineExceeded) {
  Start();
  grpc::ClientContext context;
  context.set_deadline(In(std::chrono::milliseconds(300)));
  std::unique_ptr<PlanReader> reader = stub_->Plan(&context, Request(20000, 60));
  EXPECT_EQ(Drain(*reader).error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  // The worker is free again: the next plan runs to its result.
  grpc::ClientContext next_context;
  next_context.set_deadline(In(std::chrono::milliseconds(60000)));
  std::unique_ptr<PlanReader> next = stub_->Plan(&next_context, Request(5, 2));
  EXPECT_TRUE(Drain(*next).ok());
}

TEST_F(PlannerDaemonTest, APlanPastMaxPlanTimeNamesTheServersBound) {
  options_.max_plan_time = absl::Milliseconds(200);
  Start();
  grpc::ClientContext context;
  context.set_deadline(In(std::chrono::milliseconds(60000)));
  std::unique_ptr<PlanReader> reader = stub_->Plan(&context, Request(20000, 60));
  EXPECT_TRUE(EndedWith(Drain(*reader), grpc::StatusCode::DEADLINE_EXCEEDED,
                        "planned for max_plan_time (200ms), the most this server allows"));
}

TEST_F(PlannerDaemonTest, ADrainStopsARunningPlanAtItsTimeoutAndRefusesNewOnes) {
  options_.drain_timeout = absl::Milliseconds(100);
  Start();
  grpc::ClientContext context;
  std::string plan_id;
  std::unique_ptr<PlanReader> reader = StartLongPlan(&context, &plan_id);
  ASSERT_NE(reader, nullptr) << "no progress";
  std::thread shutdown([this] { daemon_->Shutdown(); });
  EXPECT_TRUE(EndedWith(Drain(*reader), grpc::StatusCode::UNAVAILABLE,
                        "the server is shutting down and stopped plan " + plan_id));
  // A plan asked for now is refused: by the draining service, or once it has stopped, by the
  // closed port; UNAVAILABLE either way, which a client retries elsewhere.
  grpc::ClientContext late_context;
  late_context.set_deadline(In(std::chrono::milliseconds(30000)));
  std::unique_ptr<PlanReader> late = stub_->Plan(&late_context, Request(5, 2));
  EXPECT_EQ(Drain(*late).error_code(), grpc::StatusCode::UNAVAILABLE);
  shutdown.join();
}

TEST_F(PlannerDaemonTest, AControlSessionGoesFromStartThroughStepsToFinish) {
  Start();
  grpc::ClientContext context;
  context.set_deadline(In(std::chrono::milliseconds(60000)));
  std::unique_ptr<ControlStream> stream = stub_->Control(&context);
  v1::ControlRequest start = StartRequest(30);
  start.mutable_start()->mutable_options()->set_progress_interval(10);
  ASSERT_TRUE(stream->Write(start));
  v1::ControlResponse response;
  ASSERT_TRUE(stream->Read(&response));
  ASSERT_TRUE(response.has_accepted()) << "the first reply is the acceptance";
  EXPECT_FALSE(response.accepted().session_id().empty());
  EXPECT_EQ(response.accepted().timesteps(), 30);
  int progress = 0;
  while (stream->Read(&response) && response.has_progress()) ++progress;
  // Every 10 of its 30 iterations; a reader slower than the plan may get them coalesced.
  EXPECT_GE(progress, 1);
  EXPECT_LE(progress, 3);
  ASSERT_TRUE(response.has_step());
  EXPECT_EQ(response.step().frame(), 0);
  EXPECT_EQ(response.step().iterations(), 30);
  for (int frame = 1; frame <= 2; ++frame) {
    ASSERT_TRUE(stream->Write(Observation(frame, response.step())));
    ASSERT_TRUE(stream->Read(&response));
    ASSERT_TRUE(response.has_step());
    EXPECT_EQ(response.step().frame(), frame);
    EXPECT_EQ(response.step().iterations(), 2);
  }
  v1::ControlRequest finish;
  finish.mutable_finish();
  ASSERT_TRUE(stream->Write(finish));
  EXPECT_FALSE(stream->Read(&response));
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(PlannerDaemonTest, AnObservationOutOfPhaseEndsTheSessionNamingIt) {
  Start();
  {
    grpc::ClientContext context;
    context.set_deadline(In(std::chrono::milliseconds(60000)));
    std::unique_ptr<ControlStream> stream = stub_->Control(&context);
    v1::ControlResponse no_step;
    ASSERT_TRUE(stream->Write(Observation(1, no_step.step())));
    v1::ControlResponse response;
    EXPECT_FALSE(stream->Read(&response));
    EXPECT_TRUE(EndedWith(stream->Finish(), grpc::StatusCode::FAILED_PRECONDITION,
                          "observation: the session has not started"));
  }
  grpc::ClientContext context;
  context.set_deadline(In(std::chrono::milliseconds(60000)));
  std::unique_ptr<ControlStream> stream = stub_->Control(&context);
  ASSERT_TRUE(stream->Write(StartRequest(10)));
  v1::ControlResponse response;
  while (stream->Read(&response) && !response.has_step()) {
  }
  ASSERT_TRUE(response.has_step());
  ASSERT_TRUE(stream->Write(Observation(3, response.step())));
  while (stream->Read(&response)) {
  }
  EXPECT_TRUE(EndedWith(stream->Finish(), grpc::StatusCode::INVALID_ARGUMENT,
                        "observation.frame = 3; expected 1 (frames are observed in order)"));
}

TEST_F(PlannerDaemonTest, AnIdleSessionEndsAtTheIdleTimeout) {
  options_.control_idle_timeout = absl::Milliseconds(200);
  Start();
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kLongWait);
  std::unique_ptr<ControlStream> stream = stub_->Control(&context);
  ASSERT_TRUE(stream->Write(StartRequest(10)));
  v1::ControlResponse response;
  bool stepped = false;
  while (stream->Read(&response)) stepped = stepped || response.has_step();
  EXPECT_TRUE(stepped) << "the first step came before the session went idle";
  EXPECT_TRUE(
      EndedWith(stream->Finish(), grpc::StatusCode::DEADLINE_EXCEEDED, "no message for 200ms"));
}

TEST_F(PlannerDaemonTest, ADrainEndsAnOpenSessionUnavailable) {
  Start();
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kLongWait);
  std::unique_ptr<ControlStream> stream = stub_->Control(&context);
  ASSERT_TRUE(stream->Write(StartRequest(10)));
  v1::ControlResponse response;
  while (stream->Read(&response) && !response.has_step()) {
  }
  ASSERT_TRUE(response.has_step());
  std::thread shutdown([this] { daemon_->Shutdown(); });
  while (stream->Read(&response)) {
  }
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  shutdown.join();
}

TEST_F(PlannerDaemonTest, ReloadServesANewVersionAndForgetsARemovedOne) {
  Start();
  auto highest = [this] {
    grpc::ClientContext context;
    context.set_deadline(In(std::chrono::milliseconds(30000)));
    v1::GetModelRequest request;
    request.set_name("branching");
    v1::ModelInfo info;
    const grpc::Status status = stub_->GetModel(&context, request, &info);
    return status.ok() ? info.version() : -1;
  };
  EXPECT_EQ(highest(), 1);
  ASSERT_TRUE(MakeDirectories(dir_ + "/repo/branching/2").ok());
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/repo/branching/2/model.pb", model_bytes_).ok());
  EXPECT_EQ(highest(), 1) << "nothing polls: the new version waits for Reload";
  daemon_->Reload();
  EXPECT_EQ(highest(), 2);
  ASSERT_EQ(::remove((dir_ + "/repo/branching/2/model.pb").c_str()), 0);
  daemon_->Reload();
  EXPECT_EQ(highest(), 1);
}

}  // namespace
}  // namespace glean::server
