// glean-server as an operator runs it: the real daemon on 127.0.0.1, driven over gRPC by the
// generated stubs and by the client library.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/config.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/synchronization/notification.h"
#include "base/atomic_file.h"
#include "client/planner_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/io/model_file.h"
#include "models/plan.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/metric_value.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::DaemonProcess;
using ::glean::testing::MakeTempDir;
using ::glean::testing::RunGlean;
using ::glean::testing::SpawnGlean;
using ::glean::testing::WaitExit;
using std::chrono::milliseconds;

const std::string kServer = GLEAN_BIN_DIR "/glean-server";
const std::string kStrong = GLEAN_SOURCE_DIR "/model_repository/branching_strong/1/model.pb";
const std::string kWeak = GLEAN_SOURCE_DIR "/model_repository/branching_weak/1/model.pb";
const std::string kTest = GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_0_softmax10.csv";

void CopyFile(const std::string& from, const std::string& to) {
  const size_t slash = to.rfind('/');
  ASSERT_TRUE(MakeDirectories(to.substr(0, slash)).ok());
  absl::StatusOr<std::string> bytes = ReadFile(from);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  ASSERT_TRUE(WriteFileAtomically(to, *bytes).ok());
}

struct PlanStream {
  std::vector<v1::PlanEvent> events;
  grpc::Status status;
  int progress() const {
    int n = 0;
    for (const auto& e : events) n += e.has_progress();
    return n;
  }
};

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

  PlanStream RunPlan(const v1::PlanRequest& request, milliseconds deadline = milliseconds(60000),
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
    context.set_deadline(std::chrono::system_clock::now() + milliseconds(5000));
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
      std::this_thread::sleep_for(milliseconds(10));
    }
    return progress_.load() > 0;
  }
  bool WaitAccepted() {
    for (int i = 0; i < 3000 && accepted().plan_id().empty() && !done(); ++i) {
      std::this_thread::sleep_for(milliseconds(10));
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

TEST_F(ServerTest, EveryBadRequestIsRefusedNamingTheField) {
  Start({"--max_iterations=1000", "--max_candidates=100"});
  v1::PlanRequest r = Request(10, 4);
  r.set_model("missing");
  EXPECT_EQ(PlanStatus(r), grpc::StatusCode::NOT_FOUND);
  r = Request(10, 4);
  r.set_version(3);
  EXPECT_EQ(PlanStatus(r), grpc::StatusCode::NOT_FOUND);

  struct Case {
    std::function<void(v1::PlanRequest*)> edit;
    std::string message;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {[](v1::PlanRequest* q) { q->add_initial(0.5); }, "initial: 3 values given"},
      {[](v1::PlanRequest* q) { q->clear_goal(); }, "goal: 0 values given"},
      {[&](v1::PlanRequest* q) { q->set_initial(1, nan); }, "initial[1] (y) = nan is not finite"},
      {[&](v1::PlanRequest* q) { q->set_goal(0, inf); }, "goal[0] (x) = inf is not finite"},
      {[](v1::PlanRequest* q) { q->set_goal(1, 1.5); },
       "goal[1] (y) = 1.5 is outside the codec range [0, 1]"},
      {[](v1::PlanRequest* q) { q->set_initial(0, -0.1); }, "initial[0] (x) = -0.1 is outside"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_iterations(1001); },
       "options.iterations = 1001; need 1..1000"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_iterations(-5); },
       "options.iterations = -5"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_candidates(101); },
       "options.candidates = 101; need 1..100"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_rate(5); },
       "options.rate = 5; need (0, 1]"},
      {[&](v1::PlanRequest* q) { q->mutable_options()->set_rate(nan); }, "options.rate = nan"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_progress_interval(11); },
       "options.progress_interval = 11; need 0..10"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_hold_frames(29); },
       "options.hold_frames = 29; need 0..28"},
      {[](v1::PlanRequest* q) { q->mutable_options()->set_hold_frames(3); },
       "options.hold_dims is empty; hold_frames = 3"},
      {[](v1::PlanRequest* q) {
         q->mutable_options()->set_hold_frames(3);
         q->mutable_options()->add_hold_dims(2);
       },
       "options.hold_dims[0] = 2; need 0..1"},
  };
  for (const Case& c : cases) {
    v1::PlanRequest q = Request(10, 4);
    c.edit(&q);
    const PlanStream s = RunPlan(q);
    EXPECT_EQ(s.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.message;
    EXPECT_TRUE(absl::StrContains(s.status.error_message(), c.message))
        << s.status.error_message() << " vs " << c.message;
    EXPECT_TRUE(s.events.empty());
  }
}

TEST_F(ServerTest, EmptyRequiredFieldsAreInvalidArgument) {
  Start();
  EXPECT_EQ(PlanStatus(v1::PlanRequest()), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(PlanError(v1::PlanRequest()), "model: required"));
  grpc::ClientContext c1;
  v1::ModelInfo info;
  const grpc::Status get = stub_->GetModel(&c1, v1::GetModelRequest(), &info);
  EXPECT_EQ(get.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(get.error_message(), "name: required"));
  grpc::ClientContext c2;
  v1::CancelPlanResponse cancelled;
  const grpc::Status cancel = stub_->CancelPlan(&c2, v1::CancelPlanRequest(), &cancelled);
  EXPECT_EQ(cancel.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(cancel.error_message(), "plan_id: required"));
  grpc::ClientContext c3;
  v1::LoadModelResponse loaded;
  const grpc::Status load = admin_->LoadModel(&c3, v1::LoadModelRequest(), &loaded);
  EXPECT_EQ(load.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(load.error_message(), "name: required"));
}

// A hostile model name comes back bounded and escaped: a 120,000-character name is NOT_FOUND (not
// RESOURCE_EXHAUSTED for oversized metadata), and a name holding a newline and a NUL leaves one
// log line, not a forged second one.
TEST_F(ServerTest, HostileNamesGetAShortEscapedNotFoundAndOneLogLine) {
  Start();
  v1::PlanRequest r = Request(10, 4);
  r.set_model(std::string(120000, 'n'));
  const PlanStream huge = RunPlan(r);
  EXPECT_EQ(huge.status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_LT(huge.status.error_message().size(), 200u) << huge.status.error_message();
  EXPECT_TRUE(absl::StrContains(huge.status.error_message(), "(120000 bytes)"));
  grpc::ClientContext c1;
  v1::GetModelRequest get;
  get.set_name(std::string(120000, 'n'));
  v1::ModelInfo info;
  const grpc::Status got = stub_->GetModel(&c1, get, &info);
  EXPECT_EQ(got.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_LT(got.error_message().size(), 200u);

  r.set_model(std::string("evil\nplan id=forged outcome=OK\0tail", 36));
  const PlanStream forged = RunPlan(r);
  EXPECT_EQ(forged.status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(absl::StrContains(forged.status.error_message(), "evil\\nplan id=forged"));
  const std::string log = daemon_->log();
  EXPECT_EQ(log.find('\0'), std::string::npos);
  int lines_with_forged = 0, lines_starting_forged = 0, lines_with_huge_name = 0;
  for (absl::string_view line : absl::StrSplit(log, '\n')) {
    lines_with_forged += absl::StrContains(line, "id=forged");
    lines_starting_forged += absl::StartsWith(line, "plan id=forged");
    lines_with_huge_name += absl::StrContains(line, std::string(1000, 'n'));
    EXPECT_LT(line.size(), 1000u) << line.substr(0, 200);
  }
  EXPECT_EQ(lines_with_forged, 1) << log;
  EXPECT_EQ(lines_starting_forged, 0);
  EXPECT_EQ(lines_with_huge_name, 0);
}

// Log lines carry a UTC timestamp and a level.
TEST_F(ServerTest, LogLinesHaveATimestampAndALevel) {
  Start();
  ASSERT_TRUE(RunPlan(Request(5, 2)).status.ok());
  const std::string log = daemon_->log();
  int lines = 0;
  for (absl::string_view line : absl::StrSplit(log, '\n', absl::SkipEmpty())) {
    ++lines;
    ASSERT_GT(line.size(), 30u) << line;
    EXPECT_EQ(line[4], '-');
    EXPECT_EQ(line[10], 'T');
    EXPECT_EQ(line.substr(23, 2), "Z ");
    const absl::string_view rest = line.substr(25);
    EXPECT_TRUE(absl::StartsWith(rest, "INFO glean-server: ") ||
                absl::StartsWith(rest, "WARNING glean-server: ") ||
                absl::StartsWith(rest, "ERROR glean-server: "))
        << line;
  }
  EXPECT_GE(lines, 3);  // model loaded, serving, the plan
}

// A plan id is 128 random bits: one seen id tells nothing about the next, and a neighbour of a
// real id cancels nothing.
TEST_F(ServerTest, PlanIdsCannotBeGuessed) {
  Start();
  BackgroundPlan plan(stub_.get(), Request(20000, 60));
  ASSERT_TRUE(plan.WaitAccepted());
  const std::string id = plan.accepted().plan_id();
  ASSERT_EQ(id.size(), 32u) << id;
  EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
  const PlanStream other = RunPlan(Request(5, 2));
  ASSERT_TRUE(other.status.ok());
  const std::string other_id = other.events.front().accepted().plan_id();
  EXPECT_NE(other_id.substr(0, 8), id.substr(0, 8));  // no shared prefix
  std::string neighbour = id;
  neighbour.back() = neighbour.back() == '0' ? '1' : '0';
  grpc::ClientContext c1;
  v1::CancelPlanRequest cancel;
  cancel.set_plan_id(neighbour);
  v1::CancelPlanResponse response;
  EXPECT_EQ(stub_->CancelPlan(&c1, cancel, &response).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_FALSE(plan.done());
  plan.Cancel();
}

// One caller cannot take every planner thread: past its limit a plan is refused at once, naming
// the limit, and is admitted again once one of its plans has ended.
TEST_F(ServerTest, ACallerPastItsPlanLimitIsResourceExhausted) {
  Start({"--planner_threads=2", "--max_plans_per_caller=1"});
  {
    BackgroundPlan running(stub_.get(), Request(20000, 60));
    ASSERT_TRUE(running.WaitAccepted());
    const PlanStream refused = RunPlan(Request(5, 2));
    EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_TRUE(absl::StrContains(refused.status.error_message(), "max_plans_per_caller (1)"))
        << refused.status.error_message();
    // Cancelled by the server (not the client's own TryCancel), so that the stream ends only
    // after the server has counted the plan out.
    grpc::ClientContext c1;
    v1::CancelPlanRequest cancel;
    cancel.set_plan_id(running.accepted().plan_id());
    v1::CancelPlanResponse response;
    ASSERT_TRUE(stub_->CancelPlan(&c1, cancel, &response).ok());
    EXPECT_EQ(running.Wait().error_code(), grpc::StatusCode::CANCELLED);
  }
  EXPECT_TRUE(RunPlan(Request(5, 2)).status.ok());
}

// The server bounds what one plan may spend, whatever deadline its client gave.
TEST_F(ServerTest, APlanPastMaxPlanTimeEndsDeadlineExceeded) {
  Start({"--max_plan_time=300ms"});
  const PlanStream s = RunPlan(Request(20000, 60), milliseconds(60000));
  EXPECT_EQ(s.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(absl::StrContains(s.status.error_message(), "max_plan_time (300ms)"))
      << s.status.error_message();
}

// With tokens, a caller is its token: another token cannot cancel its plan, and by default each
// token may hold one less than the planner threads, so one caller never holds them all.
TEST_F(ServerTest, WithTokensOnlyThePlansCallerCancelsItAndEachCallerHasItsLimit) {
  const std::string alice = "alice-token-0123456789", bob = "bob-token-0123456789";
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/tokens", "alice " + alice + "\nbob " + bob + "\n").ok());
  Start({"--auth_token_file=" + dir_ + "/tokens", "--planner_threads=2"});
  BackgroundPlan plan(stub_.get(), Request(20000, 60), alice);
  ASSERT_TRUE(plan.WaitAccepted());
  auto cancel_as = [&](const std::string& token) {
    grpc::ClientContext context;
    context.AddMetadata("authorization", "Bearer " + token);
    v1::CancelPlanRequest cancel;
    cancel.set_plan_id(plan.accepted().plan_id());
    v1::CancelPlanResponse response;
    return stub_->CancelPlan(&context, cancel, &response);
  };
  const grpc::Status by_bob = cancel_as(bob);
  EXPECT_EQ(by_bob.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(absl::StrContains(by_bob.error_message(), "another caller"));
  EXPECT_FALSE(plan.done());

  const PlanStream second = RunPlan(Request(5, 2), milliseconds(60000), alice);
  EXPECT_EQ(second.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(absl::StrContains(second.status.error_message(), "'alice'"));
  EXPECT_TRUE(absl::StrContains(second.status.error_message(), "max_plans_per_caller (1)"));
  EXPECT_TRUE(RunPlan(Request(5, 2), milliseconds(60000), bob).status.ok());

  ASSERT_TRUE(cancel_as(alice).ok());
  EXPECT_EQ(plan.Wait().error_code(), grpc::StatusCode::CANCELLED);
}

TEST_F(ServerTest, AMissingModelRepositoryIsAnErrorNamingIt) {
  DaemonProcess missing(kServer, {"--model_repository=" + dir_ + "/no_such_dir"}, dir_);
  EXPECT_FALSE(missing.ok());
  EXPECT_EQ(missing.Wait(milliseconds(10000)), 1);
  EXPECT_TRUE(absl::StrContains(missing.log(), "model_repository"));
  EXPECT_TRUE(absl::StrContains(missing.log(), "no such directory"));
}

TEST_F(ServerTest, ClientCancellationFreesTheWorker) {
  Start({"--planner_threads=1"});
  {
    BackgroundPlan long_plan(stub_.get(), Request(20000, 60));
    ASSERT_TRUE(long_plan.WaitRunning());
    long_plan.Cancel();
    EXPECT_EQ(long_plan.Wait().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The only planner thread is free again: the next plan waits at most for the cancelled one's
  // current iteration, not for its remaining 20000.
  const PlanStream next = RunPlan(Request(50, 8));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_LT(next.events.back().result().queue_time_s(), 1.0);
}

TEST_F(ServerTest, CancelPlanStopsAPlanById) {
  Start();
  BackgroundPlan plan(stub_.get(), Request(20000, 60));
  ASSERT_TRUE(plan.WaitRunning());
  grpc::ClientContext c1;
  v1::CancelPlanRequest cancel;
  cancel.set_plan_id(plan.accepted().plan_id());
  v1::CancelPlanResponse response;
  ASSERT_TRUE(stub_->CancelPlan(&c1, cancel, &response).ok());
  const grpc::Status status = plan.Wait();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(absl::StrContains(status.error_message(), "cancelled by CancelPlan"));

  grpc::ClientContext c2;
  cancel.set_plan_id("no-such-plan");
  EXPECT_EQ(stub_->CancelPlan(&c2, cancel, &response).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServerTest, DeadlineEndsThePlanAndFreesTheWorker) {
  Start({"--planner_threads=1"});
  const PlanStream s = RunPlan(Request(20000, 60), milliseconds(300));
  EXPECT_EQ(s.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  const PlanStream next = RunPlan(Request(50, 8));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_LT(next.events.back().result().queue_time_s(), 1.0);
}

TEST_F(ServerTest, FullQueueIsResourceExhausted) {
  Start({"--planner_threads=1", "--queue_capacity=1"});
  BackgroundPlan running(stub_.get(), Request(20000, 60));
  ASSERT_TRUE(running.WaitRunning());
  BackgroundPlan queued(stub_.get(), Request(20000, 60));
  ASSERT_TRUE(queued.WaitAccepted());
  EXPECT_EQ(queued.accepted().queue_position(), 1);
  const PlanStream refused = RunPlan(Request(10, 4));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(absl::StrContains(refused.status.error_message(), "queue is full"));
}

TEST_F(ServerTest, SigtermDrainsRunningPlansAndExitsZero) {
  // A plan that runs for seconds (tens under a sanitizer), well inside the drain timeout.
  Start({"--planner_threads=1", "--drain_timeout=300s"});
  ASSERT_EQ(Health(), grpc::health::v1::HealthCheckResponse::SERVING);
  const int iterations = ::glean::testing::kSanitized ? 200 : 4000;
  BackgroundPlan plan(stub_.get(), Request(iterations, 60));
  ASSERT_TRUE(plan.WaitRunning());
  daemon_->Signal(SIGTERM);
  // While it drains: health says NOT_SERVING and new plans are turned away.
  grpc::health::v1::HealthCheckResponse::ServingStatus health = Health();
  for (int i = 0; i < 200 && health == grpc::health::v1::HealthCheckResponse::SERVING; ++i) {
    std::this_thread::sleep_for(milliseconds(5));
    health = Health();
  }
  EXPECT_EQ(health, grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(PlanStatus(Request(10, 4)), grpc::StatusCode::UNAVAILABLE);
  EXPECT_TRUE(plan.Wait().ok());
  EXPECT_EQ(plan.result().iterations(), iterations);
  EXPECT_EQ(daemon_->Wait(milliseconds(30000 * ::glean::testing::kWaitFactor)), 0)
      << daemon_->log();
}

TEST_F(ServerTest, SigtermStopsPlansAtTheDrainTimeout) {
  Start({"--drain_timeout=300ms"});
  BackgroundPlan plan(stub_.get(), Request(20000, 60));
  ASSERT_TRUE(plan.WaitRunning());
  daemon_->Signal(SIGTERM);
  const grpc::Status status = plan.Wait();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  EXPECT_EQ(daemon_->Wait(milliseconds(30000)), 0) << daemon_->log();
  EXPECT_TRUE(absl::StrContains(daemon_->log(), "outcome=unavailable"));
}

TEST_F(ServerTest, NewVersionServesNewPlansWhileOldOnesFinish) {
  Start();
  // A plan that runs for seconds, through the reload and the fresh plan.
  BackgroundPlan old_plan(stub_.get(), Request(::glean::testing::kSanitized ? 300 : 3000, 60));
  ASSERT_TRUE(old_plan.WaitRunning());
  CopyFile(kWeak, dir_ + "/repo/branching/2/model.pb");
  daemon_->Signal(SIGHUP);
  int version = 0;
  for (int i = 0; i < 500 * ::glean::testing::kWaitFactor && version != 2; ++i) {
    grpc::ClientContext c;
    v1::GetModelRequest get;
    get.set_name("branching");
    v1::ModelInfo info;
    if (stub_->GetModel(&c, get, &info).ok()) version = static_cast<int>(info.version());
    if (version != 2) std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_EQ(version, 2);
  const PlanStream fresh = RunPlan(Request(20, 4));
  ASSERT_TRUE(fresh.status.ok());
  EXPECT_EQ(fresh.events[0].accepted().version(), 2);
  EXPECT_EQ(fresh.events.back().result().version(), 2);
  EXPECT_TRUE(old_plan.Wait().ok());
  EXPECT_EQ(old_plan.result().version(), 1);

  // A corrupt version 3 is refused and version 2 keeps serving.
  ASSERT_TRUE(MakeDirectories(dir_ + "/repo/branching/3").ok());
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/repo/branching/3/model.pb", "not a model").ok());
  grpc::ClientContext c;
  v1::ReloadModelsResponse reload;
  ASSERT_TRUE(admin_->ReloadModels(&c, v1::ReloadModelsRequest(), &reload).ok());
  ASSERT_EQ(reload.failed_size(), 1);
  EXPECT_TRUE(absl::StartsWith(reload.failed(0), "branching/3: ")) << reload.failed(0);
  const PlanStream after = RunPlan(Request(20, 4));
  ASSERT_TRUE(after.status.ok());
  EXPECT_EQ(after.events.back().result().version(), 2);
}

TEST_F(ServerTest, PollFindsNewAndRemovedVersions) {
  own_poll_interval_ = true;
  Start({"--poll_interval=50ms"});
  auto served_version = [&] {
    grpc::ClientContext c;
    v1::GetModelRequest get;
    get.set_name("branching");
    v1::ModelInfo info;
    return stub_->GetModel(&c, get, &info).ok() ? info.version() : int64_t{0};
  };
  auto wait_for = [&](int64_t version) {
    for (int i = 0; i < 1000 && served_version() != version; ++i) {
      std::this_thread::sleep_for(milliseconds(10));
    }
    return served_version();
  };
  CopyFile(kWeak, dir_ + "/repo/branching/2/model.pb");
  EXPECT_EQ(wait_for(2), 2);
  ASSERT_EQ(::unlink((dir_ + "/repo/branching/2/model.pb").c_str()), 0);
  EXPECT_EQ(wait_for(1), 1);
  EXPECT_TRUE(absl::StrContains(daemon_->log(), "model removed: branching/2"));
}

TEST_F(ServerTest, AdminUnloadsAndLoadsModels) {
  Start();
  grpc::ClientContext c1;
  v1::UnloadModelRequest unload;
  unload.set_name("branching");
  v1::UnloadModelResponse unloaded;
  ASSERT_TRUE(admin_->UnloadModel(&c1, unload, &unloaded).ok());
  EXPECT_EQ(PlanStatus(Request(10, 4)), grpc::StatusCode::NOT_FOUND);
  // A rescan does not bring back what an admin unloaded.
  grpc::ClientContext c2;
  v1::ReloadModelsResponse reload;
  ASSERT_TRUE(admin_->ReloadModels(&c2, v1::ReloadModelsRequest(), &reload).ok());
  EXPECT_EQ(PlanStatus(Request(10, 4)), grpc::StatusCode::NOT_FOUND);

  grpc::ClientContext c3;
  v1::LoadModelRequest load;
  load.set_name("branching");
  v1::LoadModelResponse loaded;
  ASSERT_TRUE(admin_->LoadModel(&c3, load, &loaded).ok());
  EXPECT_EQ(loaded.versions_size(), 1);
  EXPECT_EQ(PlanStatus(Request(10, 4)), grpc::StatusCode::OK);

  grpc::ClientContext c4;
  load.set_name("../etc");
  EXPECT_EQ(admin_->LoadModel(&c4, load, &loaded).error_code(), grpc::StatusCode::NOT_FOUND);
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

TEST_F(ServerTest, AKilledClientFreesItsWorker) {
  Start({"--planner_threads=1"});
  const std::string log = dir_ + "/glean.log";
  const pid_t client = SpawnGlean({"plan", "--server", daemon_->address(), "--model", "branching",
                                   "--init", kTest, "--goal", kTest, "--iterations", "20000"},
                                  log);
  for (int i = 0; i < 3000 * ::glean::testing::kWaitFactor &&
                  !absl::StrContains(ReadFile(log).value_or(""), "iteration ");
       ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "iteration "));
  ::kill(client, SIGKILL);
  EXPECT_EQ(WaitExit(client), 128 + SIGKILL);
  // The dead client's plan stops at its next iteration; the next plan does not wait for the
  // remaining thousands.
  const PlanStream next = RunPlan(Request(50, 8));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_LT(next.events.back().result().queue_time_s(), 1.0);
  for (int i = 0; i < 500 && !absl::StrContains(daemon_->log(), "outcome=cancelled"); ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_TRUE(absl::StrContains(daemon_->log(), "outcome=cancelled")) << daemon_->log();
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

TEST_F(ServerTest, BoundedLoadHasNoErrorsButTheProvokedOnes) {
  Start({"--queue_capacity=4"});
  absl::StatusOr<std::unique_ptr<client::Planner>> planner =
      client::Planner::Connect(daemon_->address());
  ASSERT_TRUE(planner.ok());
  client::PlanRequest request;
  request.model = "branching";
  request.initial = initial_;
  request.goal = goal_;
  request.options.iterations = 20;
  request.options.candidates = 8;
  // 8 clients x 50 plans, each client with one plan in flight: the queue never overflows.
  std::atomic<int> ok{0}, exhausted{0}, other{0};
  auto run = [&](int plans, int client) {
    client::PlanRequest r = request;
    for (int i = 0; i < plans; ++i) {
      r.options.seed = client * 1000 + i;
      absl::StatusOr<client::PlanResult> result = (*planner)->Plan(r);
      if (result.ok()) {
        ++ok;
      } else if (result.status().code() == absl::StatusCode::kResourceExhausted) {
        ++exhausted;
      } else {
        ++other;
      }
    }
  };
  {
    std::vector<std::thread> clients;
    for (int c = 0; c < 4; ++c) clients.emplace_back(run, 50, c);
    for (std::thread& t : clients) t.join();
  }
  EXPECT_EQ(ok.load(), 200);
  EXPECT_EQ(exhausted.load(), 0);
  EXPECT_EQ(other.load(), 0);

  // 32 clients at once on 2 planner threads and 4 queue slots: some are refused, nothing fails.
  ok = exhausted = other = 0;
  request.options.iterations = 2000;
  {
    absl::Notification go;
    std::vector<std::thread> clients;
    for (int c = 0; c < 32; ++c) {
      clients.emplace_back([&, c] {
        go.WaitForNotification();
        run(1, c);
      });
    }
    go.Notify();
    for (std::thread& t : clients) t.join();
  }
  EXPECT_GT(exhausted.load(), 0);
  EXPECT_GE(ok.load(), 6);
  EXPECT_EQ(other.load(), 0);
  EXPECT_EQ(ok.load() + exhausted.load(), 32);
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

// A loopback port nothing listens on (bound, read, released).
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(addr);
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
    port = ntohs(addr.sin_port);
  }
  ::close(fd);
  return port;
}

TEST_F(ServerTest, AUnaryCallIsRetriedAcrossAServerThatStartsLate) {
  const int port = FreePort();
  ASSERT_GT(port, 0);
  client::ConnectionOptions options;
  options.max_attempts = 5;
  // Long enough that the server is up before the last attempt: the first fails at once.
  options.initial_backoff = absl::Seconds(2);
  options.max_backoff = absl::Seconds(5);
  options.deadline = absl::Seconds(60);
  absl::StatusOr<std::unique_ptr<client::Planner>> planner =
      client::Planner::Connect(absl::StrCat("127.0.0.1:", port), options);
  ASSERT_TRUE(planner.ok());
  absl::StatusOr<std::vector<client::ModelInfo>> models;
  std::thread call([&] { models = (*planner)->ListModels(); });
  Start({absl::StrCat("--port=", port)});
  call.join();
  ASSERT_TRUE(models.ok()) << models.status();
  ASSERT_EQ(models->size(), 1u);
  EXPECT_EQ((*models)[0].name, "branching");
}

TEST_F(ServerTest, APlanStreamRefusedUnavailableIsStartedAgainOnlyWhenAsked) {
  Start({"--planner_threads=1", "--drain_timeout=60s"});
  // A draining server refuses new plans UNAVAILABLE while its running plan continues.
  BackgroundPlan running(stub_.get(), Request(20000, 60));
  ASSERT_TRUE(running.WaitRunning());
  daemon_->Signal(SIGTERM);
  for (int i = 0; i < 200 && Health() == grpc::health::v1::HealthCheckResponse::SERVING; ++i) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_EQ(Health(), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  const std::string refused = R"(glean_plans_total{model="unknown",outcome="unavailable"})";
  client::ConnectionOptions options;
  options.max_attempts = 3;
  options.initial_backoff = absl::Milliseconds(10);
  client::PlanRequest request;
  request.model = "branching";
  request.initial = initial_;
  request.goal = goal_;
  request.options.iterations = 10;
  request.options.candidates = 4;
  for (bool retry : {false, true}) {
    options.retry_plan_streams = retry;
    absl::StatusOr<std::unique_ptr<client::Planner>> planner =
        client::Planner::Connect(daemon_->address(), options);
    ASSERT_TRUE(planner.ok());
    EXPECT_EQ((*planner)->Plan(request).status().code(), absl::StatusCode::kUnavailable);
  }
  // One refusal without retries, then three attempts with them.
  EXPECT_EQ(testing::MetricValue(daemon_->metrics_port(), refused), 4);
  running.Cancel();
  EXPECT_EQ(daemon_->Wait(milliseconds(30000)), 0) << daemon_->log();
}

// Clients that send plan after plan while SIGTERM arrives: each call before the drain gets its
// plan, each one after it UNAVAILABLE (so a client may retry elsewhere); none is CANCELLED, which
// is what gRPC answers for a call its Shutdown finds not yet taken by a reactor.
TEST_F(ServerTest, CallsArrivingAsTheDrainEndsGetAPlanOrUnavailable) {
  // Each client plans until the drain refuses it; the bound on its calls only keeps the loop
  // finite, far above what a client of a slow, busy machine sends before its SIGTERM lands.
  constexpr int kTrials = 6, kClients = 8, kMaxCallsPerClient = 100000;
  for (int trial = 0; trial < kTrials; ++trial) {
    Start({"--planner_threads=2"});
    std::vector<std::shared_ptr<grpc::Channel>> channels;
    for (int c = 0; c < kClients; ++c) {
      channels.push_back(
          grpc::CreateChannel(daemon_->address(), grpc::InsecureChannelCredentials()));
      ASSERT_TRUE(channels.back()->WaitForConnected(std::chrono::system_clock::now() +
                                                    std::chrono::seconds(10)));
    }
    std::atomic<int> planned{0}, unavailable{0}, running{0};
    absl::Mutex mu;
    std::vector<std::string> wrong;
    std::vector<std::thread> clients;
    const v1::PlanRequest request = Request(10, 4);
    for (int c = 0; c < kClients; ++c) {
      clients.emplace_back([&, c] {
        auto stub = v1::Planner::NewStub(channels[c]);
        running.fetch_add(1);
        for (int i = 0; i < kMaxCallsPerClient; ++i) {
          grpc::ClientContext context;
          context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
          auto reader = stub->Plan(&context, request);
          bool accepted = false, result = false;
          v1::PlanEvent event;
          while (reader->Read(&event)) {
            accepted = accepted || event.has_accepted();
            result = result || event.has_result();
          }
          const grpc::Status status = reader->Finish();
          if (status.ok() && accepted && result) {
            planned.fetch_add(1);
            continue;
          }
          if (status.error_code() == grpc::StatusCode::UNAVAILABLE &&
              absl::StrContains(status.error_message(), "glean-server is shutting down")) {
            unavailable.fetch_add(1);
            return;
          }
          absl::MutexLock lock(&mu);
          wrong.push_back(absl::StrCat("code ", status.error_code(), " (", status.error_message(),
                                       "), accepted ", accepted));
          return;
        }
      });
    }
    for (int i = 0; i < 1000 && (running.load() < kClients || planned.load() < 2 * kClients); ++i)
      std::this_thread::sleep_for(milliseconds(2));
    daemon_->Signal(SIGTERM);
    for (std::thread& t : clients) t.join();
    EXPECT_EQ(daemon_->Wait(milliseconds(30000)), 0) << daemon_->log();
    EXPECT_EQ(unavailable.load(), kClients) << "trial " << trial;
    const std::string log = daemon_->log();
    int logged = 0;
    for (size_t at = log.find("outcome=unavailable"); at != std::string::npos;
         at = log.find("outcome=unavailable", at + 1)) {
      ++logged;
    }
    EXPECT_GE(logged, kClients) << "every refusal has its log line";
    absl::MutexLock lock(&mu);
    for (const std::string& w : wrong) ADD_FAILURE() << "trial " << trial << ": " << w;
  }
}

// The resident set of process `pid` in KiB (VmRSS in /proc/<pid>/status); -1 if unreadable.
int64_t ResidentKib(pid_t pid) {
  absl::StatusOr<std::string> status = ReadFile(absl::StrCat("/proc/", pid, "/status"));
  if (!status.ok()) return -1;
  for (absl::string_view line : absl::StrSplit(*status, '\n')) {
    if (!absl::ConsumePrefix(&line, "VmRSS:")) continue;
    int64_t kib = -1;
    return absl::SimpleAtoi(absl::StripSuffix(absl::StripAsciiWhitespace(line), " kB"), &kib) ? kib
                                                                                              : -1;
  }
  return -1;
}

// Requests far past any plan's size are refused at the door, and the memory they passed through
// goes back to the system: the daemon's resident set ends near where it started.
TEST_F(ServerTest, LargeRequestsAreRefusedAndTheirMemoryIsGivenBack) {
  if (::glean::testing::kSanitized) {
    GTEST_SKIP() << "a sanitizer's allocator holds freed memory (ASan in quarantine), and "
                    "malloc_trim gives back only glibc's";
  }
  Start();
  ASSERT_TRUE(RunPlan(Request(20, 8)).status.ok());
  const int64_t baseline = ResidentKib(daemon_->pid());
  ASSERT_GT(baseline, 0);
  v1::PlanRequest large = Request(20, 8);
  large.mutable_initial()->Resize(100 << 17, 0.5);  // 100 MiB of doubles
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(RunPlan(large).status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  ASSERT_TRUE(RunPlan(Request(20, 8)).status.ok()) << "the server still plans";
  // The daemon trims its heap every second; 10 s is ample.
  const int64_t bound = baseline + 64 * 1024;
  int64_t after = ResidentKib(daemon_->pid());
  for (int i = 0; i < 100 && after >= bound; ++i) {
    std::this_thread::sleep_for(milliseconds(100));
    after = ResidentKib(daemon_->pid());
  }
  std::printf("VmRSS %lld KiB before, %lld KiB after four 100 MiB requests\n",
              static_cast<long long>(baseline), static_cast<long long>(after));
  EXPECT_LT(after, bound) << "within 64 MiB of the baseline";
}

}  // namespace
}  // namespace glean
