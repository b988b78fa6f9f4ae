// glean-server's life around its plans: SIGTERM drains the running plans (and stops them at the
// drain timeout) while new calls get UNAVAILABLE, and a client's retries across the drain and
// across a server that starts late; a new version serves new plans while old ones finish, the poll
// finds versions added and removed, admin unload and load, and a missing repository.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/atomic_file.h"
#include "client/planner_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/metric_value.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/server_fixture.h"

namespace glean {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::BackgroundPlan;
using ::glean::testing::CopyFile;
using ::glean::testing::DaemonProcess;
using ::glean::testing::kServer;
using ::glean::testing::kWeak;
using ::glean::testing::PlanStream;
using ::glean::testing::ServerTest;
using std::chrono::milliseconds;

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

TEST_F(ServerTest, AMissingModelRepositoryIsAnErrorNamingIt) {
  DaemonProcess missing(kServer, {"--model_repository=" + dir_ + "/no_such_dir"}, dir_);
  EXPECT_FALSE(missing.ok());
  EXPECT_EQ(missing.Wait(milliseconds(10000)), 1);
  EXPECT_TRUE(absl::StrContains(missing.log(), "model_repository"));
  EXPECT_TRUE(absl::StrContains(missing.log(), "no such directory"));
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

}  // namespace
}  // namespace glean
