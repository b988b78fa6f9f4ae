// Online planning sessions (Planner.Control) over the real glean-server on 127.0.0.1, through the
// client library and the generated stubs: a session that reaches its goal, the same commands
// for the same seed and observations, every way a session ends (finish, cancel, a client that
// disappears, idle timeout, deadline, --max_sessions, SIGTERM), and every bad message.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "base/atomic_file.h"
#include "client/control_session.h"
#include "client/planner_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/io/model_file.h"
#include "models/online_planner.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/metric_value.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/status_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::DaemonProcess;
using ::glean::testing::HasError;
using ::glean::testing::MakeTempDir;
using ::glean::testing::MetricValue;
using std::chrono::milliseconds;

const std::string kServer = GLEAN_BIN_DIR "/glean-server";
const std::string kClient = GLEAN_BIN_DIR "/control_test_client";
const std::string kModel = GLEAN_SOURCE_DIR "/model_repository/branching_intermediate/1/model.pb";
const std::string kTest = GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_0_softmax10.csv";
constexpr int kT = 30;

// The status that ended a stream of the generated stub, as the client library reports it.
absl::Status FromGrpc(const grpc::Status& s) {
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()), s.error_message());
}

// The rows of a client trajectory.
std::vector<double> Row(const client::Trajectory& t, int k) {
  const auto begin = t.values.begin() + static_cast<long>(k) * t.dims();
  return std::vector<double>(begin, begin + t.dims());
}

class ControlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("control_test_");
    absl::StatusOr<std::string> bytes = ReadFile(kModel);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    ASSERT_TRUE(MakeDirectories(dir_ + "/repo/branching/1").ok());
    ASSERT_TRUE(WriteFileAtomically(dir_ + "/repo/branching/1/model.pb", *bytes).ok());
    absl::StatusOr<models::Model> model = models::ReadModelFile(kModel);
    ASSERT_TRUE(model.ok()) << model.status();
    absl::StatusOr<models::Dataset> test =
        models::LoadDataset(kTest, model->spec.codec, model->spec.timesteps);
    ASSERT_TRUE(test.ok()) << test.status();
    const models::Trajectory& t = test->raw[0];
    first_frame_ = {t(0, 0), t(0, 1)};
    goal_ = {t(t.rows() - 1, 0), t(t.rows() - 1, 1)};
  }

  void Start(std::vector<std::string> flags = {}) {
    flags.push_back("--model_repository=" + dir_ + "/repo");
    flags.push_back("--poll_interval=0");
    daemon_ = std::make_unique<DaemonProcess>(kServer, flags, dir_);
    ASSERT_TRUE(daemon_->ok()) << daemon_->log();
    absl::StatusOr<std::unique_ptr<client::Planner>> planner =
        client::Planner::Connect(daemon_->address());
    ASSERT_TRUE(planner.ok()) << planner.status();
    planner_ = *std::move(planner);
    stub_ = v1::Planner::NewStub(
        grpc::CreateChannel(daemon_->address(), grpc::InsecureChannelCredentials()));
  }

  client::ControlSettings Settings(uint64_t seed = 3) const {
    client::ControlSettings s;
    s.model = "branching";
    s.first_frame = first_frame_;
    s.goal = goal_;
    s.options.iterations = 300;
    s.options.candidates = 16;
    s.options.seed = seed;
    s.step_iterations = 20;
    s.step_candidates = 2;
    return s;
  }

  v1::ControlRequest StartRequest(int iterations = 50, int candidates = 8) const {
    v1::ControlRequest r;
    v1::ControlStart* s = r.mutable_start();
    s->set_model("branching");
    for (double v : first_frame_) s->add_first_frame(v);
    for (double v : goal_) s->add_goal(v);
    s->mutable_options()->set_iterations(iterations);
    s->mutable_options()->set_candidates(candidates);
    s->set_step_iterations(2);
    return r;
  }

  static v1::ControlRequest Observation(int frame, std::vector<double> values) {
    v1::ControlRequest r;
    r.mutable_observation()->set_frame(frame);
    for (double v : values) r.mutable_observation()->add_values(v);
    return r;
  }

  // Sends `requests` on one raw stream, reading every reply after each; the status that ends
  // the stream.
  absl::Status RawSession(const std::vector<v1::ControlRequest>& requests) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + milliseconds(60000));
    auto stream = stub_->Control(&context);
    v1::ControlResponse response;
    for (const v1::ControlRequest& r : requests) {
      if (!stream->Write(r)) break;
      bool stepped = r.has_finish();
      while (!stepped && stream->Read(&response)) stepped = response.has_step();
      if (!stepped) break;
    }
    stream->WritesDone();
    while (stream->Read(&response)) {
    }
    return FromGrpc(stream->Finish());
  }

  double Metric(const std::string& sample) const {
    return MetricValue(daemon_->metrics_port(), sample);
  }

  // Waits (at most 10 s) until no session is open.
  bool AllSessionsClose() const {
    for (int i = 0; i < 1000; ++i) {
      if (Metric("glean_control_sessions") == 0) return true;
      std::this_thread::sleep_for(milliseconds(10));
    }
    return false;
  }

  std::string dir_;
  std::vector<double> first_frame_, goal_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<client::Planner> planner_;
  std::unique_ptr<v1::Planner::Stub> stub_;
};

using ControlStream = grpc::ClientReaderWriter<v1::ControlRequest, v1::ControlResponse>;

// Reads (at most 100 messages) until the first plan's first progress: the plan is running.
bool ReadToFirstProgress(ControlStream& stream) {
  v1::ControlResponse response;
  for (int i = 0; i < 100 && stream.Read(&response); ++i) {
    if (response.has_progress()) return true;
  }
  return false;
}

// The next frame as a perfect executor observes it: the one the last step commanded.
absl::StatusOr<client::ControlStep> ObserveCommanded(client::ControlSession& session) {
  return session.Observe(Row(session.last_step().commands, 0));
}

// What a perfect executor sees: each observed frame is the frame the previous step commanded.
struct ExecutedRun {
  std::vector<client::ControlStep> steps;  // the opening, then one per observation
  std::vector<std::vector<double>> observed;
};

ExecutedRun PerfectExecutor(client::ControlSession& session) {
  ExecutedRun run;
  run.steps.push_back(session.last_step());
  for (int t = 1; t < kT; ++t) {
    const std::vector<double> frame = Row(run.steps.back().commands, 0);
    run.observed.push_back(frame);
    absl::StatusOr<client::ControlStep> step = session.Observe(frame);
    EXPECT_TRUE(step.ok()) << step.status();
    if (!step.ok()) break;
    run.steps.push_back(*step);
  }
  return run;
}

TEST_F(ControlTest, APerfectExecutorReachesTheGoal) {
  Start();
  absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
      planner_->StartControl(Settings());
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_FALSE((*session)->session_id().empty());
  const client::ControlStep& opening = (*session)->last_step();
  EXPECT_EQ(opening.frame, 0);
  EXPECT_EQ(opening.iterations, 300);
  const ExecutedRun run = PerfectExecutor(**session);
  ASSERT_EQ(run.steps.size(), static_cast<size_t>(kT));
  for (int t = 0; t < kT; ++t) {
    const client::ControlStep& s = run.steps[t];
    SCOPED_TRACE(t);
    EXPECT_EQ(s.frame, t);
    // One frame of commands, none after the last frame.
    EXPECT_EQ(s.commands.steps, t < kT - 1 ? 1 : 0);
    EXPECT_EQ(s.commands.dims(), 2);
    if (t > 0) {
      EXPECT_EQ(s.iterations, 20);
    }
    EXPECT_TRUE(std::isfinite(s.loss));
    EXPECT_GT(s.reconstruction, 0);
    EXPECT_GE(s.goal_deviation, 0);
    EXPECT_GT(s.kld_pq_sum, 0);
    EXPECT_GE(s.observed_rmse, 0);
    EXPECT_GT(s.step_time_s, 0);
    EXPECT_FALSE(s.deadline_missed);
    EXPECT_EQ(s.plan.steps, 0);  // not asked for
  }
  // The executed frames follow the plan, so the last plan's last frame is on the goal.
  EXPECT_LT(run.steps.back().goal_deviation, 0.01);
  EXPECT_LT(run.steps.back().observed_rmse, 0.05);
  // After the last frame there is nothing to observe.
  EXPECT_TRUE(HasError((*session)->Observe(first_frame_).status(),
                       absl::StatusCode::kFailedPrecondition,
                       {"observation.frame = 30", "the last frame (29) has been observed"}));
  EXPECT_TRUE(HasError((*session)->Finish(), absl::StatusCode::kFailedPrecondition, {"has ended"}));

  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_step_duration_seconds_count"), kT - 1);
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"error\"}"), 1);
}

// A session that leaves step_iterations unset gets the model's plan defaults'; one that sets it,
// its own.
TEST_F(ControlTest, StepsTakeTheModelsStepIterationsUnlessTheSessionSetsThem) {
  absl::StatusOr<models::Model> model = models::ReadModelFile(kModel);
  ASSERT_TRUE(model.ok()) << model.status();
  model->plan_defaults.step_iterations = 7;
  ASSERT_TRUE(models::WriteModelFile(dir_ + "/repo/branching/1/model.pb", *model).ok());
  Start();
  absl::StatusOr<client::ModelInfo> info = planner_->GetModel("branching");
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->default_step_iterations, 7);
  for (const int asked : {0, 5}) {
    SCOPED_TRACE(asked);
    client::ControlSettings settings = Settings();
    settings.step_iterations = asked;
    absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
        planner_->StartControl(settings);
    ASSERT_TRUE(session.ok()) << session.status();
    EXPECT_EQ((*session)->last_step().iterations, 300);  // the first plan's
    absl::StatusOr<client::ControlStep> step = ObserveCommanded(**session);
    ASSERT_TRUE(step.ok()) << step.status();
    EXPECT_EQ(step->iterations, asked == 0 ? 7 : asked);
    EXPECT_TRUE((*session)->Finish().ok());
  }
}

TEST_F(ControlTest, SameSeedAndObservationsGiveTheSameCommands) {
  Start();
  client::ControlSettings settings = Settings(/*seed=*/11);
  settings.include_plan = true;
  settings.commands_ahead = 3;
  settings.command_smoothing = 1;  // each step's commands are its plan's rows
  absl::StatusOr<std::unique_ptr<client::ControlSession>> first = planner_->StartControl(settings);
  ASSERT_TRUE(first.ok()) << first.status();
  const ExecutedRun a = PerfectExecutor(**first);
  EXPECT_TRUE((*first)->Finish().ok());
  ASSERT_EQ(a.steps.size(), static_cast<size_t>(kT));
  EXPECT_EQ(a.steps[0].commands.steps, 3);
  EXPECT_EQ(a.steps[kT - 2].commands.steps, 1);  // fewer near the end
  EXPECT_EQ(a.steps[5].plan.steps, kT);
  // The commands are the plan's next frames.
  EXPECT_EQ(Row(a.steps[5].commands, 1), Row(a.steps[5].plan, 7));

  absl::StatusOr<std::unique_ptr<client::ControlSession>> second = planner_->StartControl(settings);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_NE((*second)->session_id(), (*first)->session_id());
  EXPECT_EQ((*second)->last_step().commands.values, a.steps[0].commands.values);
  for (int t = 1; t < kT; ++t) {
    absl::StatusOr<client::ControlStep> step = (*second)->Observe(a.observed[t - 1]);
    ASSERT_TRUE(step.ok()) << step.status();
    EXPECT_EQ(step->commands.values, a.steps[t].commands.values) << "frame " << t;  // bit for bit
    EXPECT_EQ(step->loss, a.steps[t].loss) << "frame " << t;
  }
  EXPECT_TRUE((*second)->Finish().ok());

  // The observed frames' weight reaches the planner: the same observation, another step.
  settings.observed_weight = 50;
  absl::StatusOr<std::unique_ptr<client::ControlSession>> weighted =
      planner_->StartControl(settings);
  ASSERT_TRUE(weighted.ok()) << weighted.status();
  EXPECT_EQ((*weighted)->last_step().commands.values, a.steps[0].commands.values);
  absl::StatusOr<client::ControlStep> step = (*weighted)->Observe(a.observed[0]);
  ASSERT_TRUE(step.ok()) << step.status();
  EXPECT_NE(step->loss, a.steps[1].loss);
  EXPECT_TRUE((*weighted)->Finish().ok());
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"finished\"}"), 3);
}

// The goal weight and its schedule, the command smoothing, the decoding and the held frames of
// a start reach the session's planner: the same observations, the steps they should change.
TEST_F(ControlTest, TheStepOptionsReachThePlanner) {
  Start();
  constexpr int kSteps = 4;  // the opening and three observations
  client::ControlSettings base = Settings(/*seed=*/5);
  base.include_plan = true;
  base.commands_ahead = 3;
  // The steps as they were before these options: the goal once, each plan's own rows.
  base.goal_weight = 1;
  base.goal_weight_schedule = client::GoalWeightSchedule::kConstant;
  base.command_smoothing = 1;
  std::vector<std::vector<double>> observed;
  auto run = [&](const client::ControlSettings& settings) {
    std::vector<client::ControlStep> steps;
    absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
        planner_->StartControl(settings);
    EXPECT_TRUE(session.ok()) << session.status();
    if (!session.ok()) return steps;
    steps.push_back((*session)->last_step());
    for (int t = 1; t < kSteps; ++t) {
      // The frames the default session commanded, for every session.
      if (observed.size() < static_cast<size_t>(t))
        observed.push_back(Row(steps.back().commands, 0));
      absl::StatusOr<client::ControlStep> step = (*session)->Observe(observed[t - 1]);
      EXPECT_TRUE(step.ok()) << step.status();
      if (!step.ok()) break;
      steps.push_back(*step);
    }
    EXPECT_TRUE((*session)->Finish().ok());
    EXPECT_EQ(steps.size(), static_cast<size_t>(kSteps));
    return steps;
  };
  const std::vector<client::ControlStep> plain = run(base);
  ASSERT_EQ(plain.size(), static_cast<size_t>(kSteps));

  client::ControlSettings s = base;
  s.goal_weight = 5;
  std::vector<client::ControlStep> steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  EXPECT_EQ(steps[0].plan.values, plain[0].plan.values);  // the first plan is the offline one
  EXPECT_NE(steps[1].loss, plain[1].loss);

  s = base;
  s.goal_weight_schedule = client::GoalWeightSchedule::kPerObservedFrame;
  steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  EXPECT_EQ(steps[0].plan.values, plain[0].plan.values);
  EXPECT_NE(steps[1].loss, plain[1].loss);
  // A session that names none of them gets the server's defaults, those of OnlinePlanOptions.
  s = base;
  s.goal_weight = 0;
  s.goal_weight_schedule = client::GoalWeightSchedule::kServerDefault;
  s.command_smoothing = 0;
  const std::vector<client::ControlStep> defaults = run(s);
  s.goal_weight = models::kDefaultGoalWeight;
  s.goal_weight_schedule = client::GoalWeightSchedule::kPerObservedFrame;
  s.command_smoothing = models::kDefaultCommandSmoothing;
  steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  ASSERT_EQ(defaults.size(), static_cast<size_t>(kSteps));
  EXPECT_EQ(steps[kSteps - 1].loss, defaults[kSteps - 1].loss);
  EXPECT_EQ(steps[kSteps - 1].commands.values, defaults[kSteps - 1].commands.values);
  EXPECT_NE(steps[kSteps - 1].loss, plain[kSteps - 1].loss);

  // Smoothing changes the commands only: each is the mean of the last three plans' frames.
  s = base;
  s.command_smoothing = 3;
  steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  for (int t = 0; t < kSteps; ++t) {
    EXPECT_EQ(steps[t].plan.values, plain[t].plan.values) << "frame " << t;
    ASSERT_EQ(steps[t].commands.steps, 3);
    const int n = std::min(t + 1, 3);
    for (int r = 0; r < 3; ++r) {
      for (int d = 0; d < 2; ++d) {
        double mean = 0;
        for (int p = t - n + 1; p <= t; ++p) mean += steps[p].plan.at(t + 1 + r, d);
        EXPECT_NEAR(steps[t].commands.at(r, d), mean / n, 1e-12) << "frame " << t;
      }
    }
  }
  EXPECT_NE(steps[2].commands.values, plain[2].commands.values);

  // The posterior-mean decoding changes the plans, not the optimisation; false is the default.
  s = base;
  s.decode_posterior_mean = true;
  steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  EXPECT_EQ(steps[0].plan.values, plain[0].plan.values);
  EXPECT_EQ(steps[1].loss, plain[1].loss);
  EXPECT_NE(steps[1].plan.values, plain[1].plan.values);
  s.decode_posterior_mean = false;
  steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  EXPECT_EQ(steps[kSteps - 1].plan.values, plain[kSteps - 1].plan.values);

  // Held frames change the first plan (it holds frames 1..5 at frame 0's values).
  s = base;
  s.options.hold_frames = 5;
  s.options.hold_dims = {0, 1};
  steps = run(s);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
  EXPECT_NE(steps[0].plan.values, plain[0].plan.values);
  ASSERT_TRUE(AllSessionsClose());
}

TEST_F(ControlTest, ASessionKeepsItsModelThroughAnUnload) {
  Start();
  absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
      planner_->StartControl(Settings());
  ASSERT_TRUE(session.ok()) << session.status();
  auto admin = v1::PlannerAdmin::NewStub(
      grpc::CreateChannel(daemon_->address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::UnloadModelRequest unload;
  unload.set_name("branching");
  v1::UnloadModelResponse unloaded;
  ASSERT_TRUE(admin->UnloadModel(&context, unload, &unloaded).ok());
  EXPECT_EQ(planner_->StartControl(Settings()).status().code(), absl::StatusCode::kNotFound);
  // The open session goes on with the model it holds.
  for (int t = 1; t <= 3; ++t) {
    absl::StatusOr<client::ControlStep> step = ObserveCommanded(**session);
    ASSERT_TRUE(step.ok()) << step.status();
    EXPECT_EQ(step->frame, t);
  }
  EXPECT_TRUE((*session)->Finish().ok());
}

TEST_F(ControlTest, StepDeadlineMissesAreCountedNotFatal) {
  Start();
  client::ControlSettings settings = Settings();
  settings.step_deadline = absl::Nanoseconds(1);  // every step misses it
  absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
      planner_->StartControl(settings);
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_FALSE((*session)->last_step().deadline_missed);  // the opening has no step deadline
  for (int t = 1; t <= 3; ++t) {
    absl::StatusOr<client::ControlStep> step = ObserveCommanded(**session);
    ASSERT_TRUE(step.ok()) << step.status();
    EXPECT_TRUE(step->deadline_missed);
  }
  EXPECT_TRUE((*session)->Finish().ok());
  EXPECT_EQ(Metric("glean_control_deadline_misses_total"), 3);
}

TEST_F(ControlTest, CancelMidPlanFreesTheSession) {
  Start({"--max_sessions=1"});
  grpc::ClientContext context;
  auto stream = stub_->Control(&context);
  ASSERT_TRUE(stream->Write(StartRequest(/*iterations=*/20000, /*candidates=*/60)));
  ASSERT_TRUE(ReadToFirstProgress(*stream));
  v1::ControlResponse response;
  EXPECT_EQ(Metric("glean_control_sessions"), 1);
  context.TryCancel();
  while (stream->Read(&response)) {
  }
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The plan stops at its next iteration and the only session slot is free again.
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"cancelled\"}"), 1);
  absl::StatusOr<std::unique_ptr<client::ControlSession>> next = planner_->StartControl(Settings());
  ASSERT_TRUE(next.ok()) << next.status();

  // The client library's Cancel ends a session between steps.
  (*next)->Cancel();
  (*next)->Cancel();  // idempotent
  EXPECT_TRUE(HasError((*next)->Observe(first_frame_).status(),
                       absl::StatusCode::kFailedPrecondition, {"has ended"}));
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"cancelled\"}"), 2);
}

TEST_F(ControlTest, AKilledClientFreesItsSession) {
  Start({"--max_sessions=1"});
  const std::string log = dir_ + "/client.log";
  const std::string first = std::to_string(first_frame_[0]) + "," + std::to_string(first_frame_[1]);
  const std::string goal = std::to_string(goal_[0]) + "," + std::to_string(goal_[1]);
  const pid_t client =
      glean::testing::Spawn({kClient, daemon_->address(), "branching", first, goal}, log);
  for (int i = 0; i < 3000 && !absl::StrContains(ReadFile(log).value_or(""), "open"); ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "open")) << ReadFile(log).value_or("");
  EXPECT_EQ(Metric("glean_control_sessions"), 1);
  ::kill(client, SIGKILL);
  EXPECT_EQ(glean::testing::WaitExit(client), 128 + SIGKILL);
  ASSERT_TRUE(AllSessionsClose()) << daemon_->log();
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"cancelled\"}"), 1);
  absl::StatusOr<std::unique_ptr<client::ControlSession>> next = planner_->StartControl(Settings());
  EXPECT_TRUE(next.ok()) << next.status();
}

TEST_F(ControlTest, AnIdleSessionTimesOut) {
  Start({"--control_idle_timeout=300ms"});
  absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
      planner_->StartControl(Settings());
  ASSERT_TRUE(session.ok()) << session.status();
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_TRUE(HasError(ObserveCommanded(**session).status(), absl::StatusCode::kDeadlineExceeded,
                       {"no message for 300ms", "--control_idle_timeout"}));
  // A stream that never sends its start times out the same way.
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + milliseconds(30000));
  auto silent = stub_->Control(&context);
  v1::ControlResponse response;
  EXPECT_FALSE(silent->Read(&response));
  EXPECT_TRUE(HasError(FromGrpc(silent->Finish()), absl::StatusCode::kDeadlineExceeded,
                       {"--control_idle_timeout"}));
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"timed_out\"}"), 2);
}

TEST_F(ControlTest, TheClientsDeadlineEndsTheSession) {
  Start();
  client::ControlSettings settings = Settings();
  settings.options.iterations = 20000;
  settings.options.candidates = 60;
  settings.deadline = absl::Milliseconds(1000);
  EXPECT_EQ(planner_->StartControl(settings).status().code(), absl::StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"timed_out\"}"), 1);
}

TEST_F(ControlTest, MaxSessionsRefusesOneMore) {
  Start({"--max_sessions=2"});
  absl::StatusOr<std::unique_ptr<client::ControlSession>> a = planner_->StartControl(Settings());
  absl::StatusOr<std::unique_ptr<client::ControlSession>> b = planner_->StartControl(Settings());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(Metric("glean_control_sessions"), 2);
  EXPECT_TRUE(HasError(planner_->StartControl(Settings()).status(),
                       absl::StatusCode::kResourceExhausted, {"--max_sessions = 2"}));
  EXPECT_TRUE((*a)->Finish().ok());
  for (int i = 0; i < 1000 && Metric("glean_control_sessions") != 1; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_EQ(Metric("glean_control_sessions"), 1);
  EXPECT_TRUE(planner_->StartControl(Settings()).ok());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"rejected\"}"), 1);
}

TEST_F(ControlTest, SigtermEndsSessionsAfterTheirStepAndExitsZero) {
  Start({"--drain_timeout=300s"});
  absl::StatusOr<std::unique_ptr<client::ControlSession>> idle = planner_->StartControl(Settings());
  ASSERT_TRUE(idle.ok()) << idle.status();
  // A session whose first plan is still running when the signal comes.
  grpc::ClientContext context;
  auto stream = stub_->Control(&context);
  // Seconds of planning (tens under a sanitizer), which end well inside the drain timeout.
  const int iterations = ::glean::testing::kSanitized ? 150 : 3000;
  ASSERT_TRUE(stream->Write(StartRequest(iterations, /*candidates=*/60)));
  ASSERT_TRUE(ReadToFirstProgress(*stream));
  v1::ControlResponse response;
  daemon_->Signal(SIGTERM);
  // The running session still gets its step, then the stream ends UNAVAILABLE.
  bool stepped = false;
  while (stream->Read(&response)) stepped = stepped || response.has_step();
  EXPECT_TRUE(stepped);
  const grpc::Status running = stream->Finish();
  EXPECT_EQ(running.error_code(), grpc::StatusCode::UNAVAILABLE) << running.error_message();
  EXPECT_TRUE(absl::StrContains(running.error_message(), "ended after frame 0"));
  EXPECT_TRUE(HasError(ObserveCommanded(**idle).status(), absl::StatusCode::kUnavailable,
                       {"shutting down"}));
  EXPECT_EQ(daemon_->Wait(milliseconds(30000 * ::glean::testing::kWaitFactor)), 0)
      << daemon_->log();
  EXPECT_TRUE(absl::StrContains(daemon_->log(), "outcome=drained")) << daemon_->log();
}

TEST_F(ControlTest, SessionsSideBySideAllFinishAndClose) {
  Start({"--max_sessions=7"});
  // 6 clients x 3 whole sessions, each client with one session open at a time, while a seventh
  // opens and cancels sessions mid-plan. A session is refused only in the moment between a
  // client's end of a session and the server's release of it; nothing else fails, every
  // session is counted once, and nothing stays open.
  std::atomic<int> finished{0}, failed{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 6; ++c) {
    clients.emplace_back([&, c] {
      for (int i = 0; i < 3; ++i) {
        absl::StatusOr<std::unique_ptr<client::ControlSession>> session =
            planner_->StartControl(Settings(/*seed=*/c * 10 + i));
        if (!session.ok()) {
          ++failed;
          continue;
        }
        const ExecutedRun run = PerfectExecutor(**session);
        if (run.steps.size() == static_cast<size_t>(kT) && (*session)->Finish().ok()) {
          ++finished;
        } else {
          ++failed;
        }
      }
    });
  }
  int cancelled = 0;
  for (int i = 0; i < 10; ++i) {
    grpc::ClientContext context;
    auto stream = stub_->Control(&context);
    stream->Write(StartRequest(/*iterations=*/20000, /*candidates=*/60));
    // Either the plan runs and is cancelled, or the server is full and refuses the session.
    const bool running = ReadToFirstProgress(*stream);
    if (running) context.TryCancel();
    v1::ControlResponse response;
    while (stream->Read(&response)) {
    }
    const grpc::StatusCode code = stream->Finish().error_code();
    EXPECT_EQ(code, running ? grpc::StatusCode::CANCELLED : grpc::StatusCode::RESOURCE_EXHAUSTED);
    cancelled += running;
    // The client knows at once; the server releases the session once its plan has stopped.
    for (int k = 0; k < 1000 && running &&
                    Metric("glean_control_sessions_total{outcome=\"cancelled\"}") < cancelled;
         ++k) {
      std::this_thread::sleep_for(milliseconds(10));
    }
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(finished.load() + failed.load(), 18);
  EXPECT_GE(finished.load(), 12);
  EXPECT_GE(cancelled, 1);
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"finished\"}"), finished.load());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"cancelled\"}"), cancelled);
  const double rejected = Metric("glean_control_sessions_total{outcome=\"rejected\"}");
  EXPECT_EQ(std::max(0.0, rejected), failed.load() + (10 - cancelled));
}

TEST_F(ControlTest, EveryBadMessageIsRefusedNamingTheField) {
  Start();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const v1::ControlRequest start = StartRequest();
  const std::vector<double> ok_frame = first_frame_;
  struct Case {
    std::vector<v1::ControlRequest> requests;
    absl::StatusCode code;
    std::vector<std::string> parts;
  };
  std::vector<Case> cases = {
      {{Observation(1, ok_frame)},
       absl::StatusCode::kFailedPrecondition,
       {"observation: the session has not started"}},
      {{start, start},
       absl::StatusCode::kFailedPrecondition,
       {"start: session", "already started"}},
      {{start, Observation(1, ok_frame), Observation(1, ok_frame)},
       absl::StatusCode::kInvalidArgument,
       {"observation.frame = 1; expected 2", "observed already"}},
      {{start, Observation(3, ok_frame)},
       absl::StatusCode::kInvalidArgument,
       {"observation.frame = 3; expected 1", "in order"}},
      {{start, Observation(1, {0.5})},
       absl::StatusCode::kInvalidArgument,
       {"observation.values: 1 values given; the model needs 2"}},
      {{start, Observation(1, {0.5, nan})},
       absl::StatusCode::kInvalidArgument,
       {"observation.values[1] (y) = nan is not finite"}},
      {{start, Observation(1, {inf, 0.5})},
       absl::StatusCode::kInvalidArgument,
       {"observation.values[0] (x) = inf is not finite"}},
      {{start, Observation(1, {0.5, 7})},
       absl::StatusCode::kInvalidArgument,
       {"observation.values[1] (y) = 7 is outside the codec range"}},
      {{v1::ControlRequest()}, absl::StatusCode::kInvalidArgument, {"request: empty"}},
  };
  // Bad starts.
  v1::ControlRequest r = start;
  r.mutable_start()->set_model("no\nsuch");
  cases.push_back({{r}, absl::StatusCode::kNotFound, {"start.model = 'no\\nsuch'"}});
  r = start;
  r.mutable_start()->set_version(7);
  cases.push_back(
      {{r}, absl::StatusCode::kNotFound, {"start.version: model 'branching' has no version 7"}});
  r = start;
  r.mutable_start()->clear_goal();
  cases.push_back({{r}, absl::StatusCode::kInvalidArgument, {"start.goal: 0 values given"}});
  r = start;
  r.mutable_start()->set_first_frame(0, nan);
  cases.push_back({{r}, absl::StatusCode::kInvalidArgument, {"start.first_frame[0] (x) = nan"}});
  r = start;
  r.mutable_start()->set_step_candidates(9);
  cases.push_back({{r}, absl::StatusCode::kInvalidArgument, {"start.step_candidates = 9"}});
  r = start;
  r.mutable_start()->mutable_options()->set_iterations(20001);
  cases.push_back({{r},
                   absl::StatusCode::kInvalidArgument,
                   {"start.options.iterations = 20001; need 1..20000"}});
  r = start;
  r.mutable_start()->mutable_options()->set_candidates(-3);
  cases.push_back(
      {{r}, absl::StatusCode::kInvalidArgument, {"start.options.candidates = -3; need 1..1024"}});
  r = start;
  r.mutable_start()->mutable_options()->set_progress_interval(51);
  cases.push_back({{r},
                   absl::StatusCode::kInvalidArgument,
                   {"start.options.progress_interval = 51; need 0..50"}});
  r = start;
  r.mutable_start()->mutable_options()->set_return_all_candidates(true);
  cases.push_back(
      {{r},
       absl::StatusCode::kInvalidArgument,
       {"start.options.return_all_candidates = true; a session returns no candidates"}});
  r = start;
  r.mutable_start()->set_observed_weight(-1);
  cases.push_back({{r}, absl::StatusCode::kInvalidArgument, {"start.observed_weight = -1"}});
  r = start;
  r.mutable_start()->set_goal_weight(-1);
  cases.push_back(
      {{r}, absl::StatusCode::kInvalidArgument, {"start.goal_weight = -1; need (0, 1000]"}});
  r = start;
  r.mutable_start()->set_goal_weight_schedule(static_cast<v1::GoalWeightSchedule>(7));
  cases.push_back({{r},
                   absl::StatusCode::kInvalidArgument,
                   {"start.goal_weight_schedule = 7; need 0..2 (0: the server's"}});
  r = start;
  r.mutable_start()->set_command_smoothing(11);
  cases.push_back(
      {{r}, absl::StatusCode::kInvalidArgument, {"start.command_smoothing = 11; need 1..10"}});
  r = start;
  r.mutable_start()->set_command_smoothing(-1);
  cases.push_back(
      {{r}, absl::StatusCode::kInvalidArgument, {"start.command_smoothing = -1; need 1..10"}});
  r = start;
  r.mutable_start()->mutable_options()->set_hold_frames(40);
  r.mutable_start()->mutable_options()->add_hold_dims(0);
  cases.push_back(
      {{r}, absl::StatusCode::kInvalidArgument, {"start.options.hold_frames = 40; need 0..28"}});
  r = start;
  r.mutable_start()->mutable_options()->set_hold_frames(3);
  cases.push_back({{r},
                   absl::StatusCode::kInvalidArgument,
                   {"start.options.hold_dims is empty; hold_frames = 3 needs the dims to hold"}});
  r = start;
  r.mutable_start()->mutable_options()->set_hold_frames(3);
  r.mutable_start()->mutable_options()->add_hold_dims(2);
  cases.push_back(
      {{r}, absl::StatusCode::kInvalidArgument, {"start.options.hold_dims[0] = 2; need 0..1"}});
  r = start;
  r.mutable_start()->set_commands_ahead(30);
  cases.push_back({{r}, absl::StatusCode::kInvalidArgument, {"start.commands_ahead = 30"}});
  r = start;
  r.mutable_start()->set_step_deadline_s(-1);
  cases.push_back({{r}, absl::StatusCode::kInvalidArgument, {"start.step_deadline_s = -1"}});
  for (const Case& c : cases) {
    const absl::Status status = RawSession(c.requests);
    SCOPED_TRACE(status.ToString());
    EXPECT_EQ(status.code(), c.code);
    for (const std::string& part : c.parts) EXPECT_TRUE(absl::StrContains(status.message(), part));
  }
  // Caller strings reach the log escaped.
  EXPECT_TRUE(absl::StrContains(daemon_->log(), "no\\nsuch")) << daemon_->log();
  EXPECT_FALSE(absl::StrContains(daemon_->log(), "no\nsuch"));
  ASSERT_TRUE(AllSessionsClose());
  EXPECT_EQ(Metric("glean_control_sessions_total{outcome=\"error\"}"),
            static_cast<double>(cases.size()));
}

}  // namespace
}  // namespace glean
