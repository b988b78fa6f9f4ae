// The bounds glean-server keeps on plans: a caller's plan limit, with tokens too (where only the
// plan's caller may cancel it), the server's max_plan_time, a plan ended by its client, by
// CancelPlan, by its deadline or by its client's death, each freeing its planner thread at once, a
// full queue, and a bounded load with no errors but the provoked ones.
#include <signal.h>
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/synchronization/notification.h"
#include "base/atomic_file.h"
#include "client/planner_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/server_fixture.h"

namespace glean {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::BackgroundPlan;
using ::glean::testing::kTest;
using ::glean::testing::PlanStream;
using ::glean::testing::ServerTest;
using ::glean::testing::SpawnGlean;
using ::glean::testing::WaitExit;
using std::chrono::milliseconds;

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

}  // namespace
}  // namespace glean
