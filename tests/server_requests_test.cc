// What glean-server makes of the requests it gets: every bad field refused INVALID_ARGUMENT with a
// message naming it, empty required fields, hostile model names bounded and escaped in the answer
// and the log, the log lines' form, plan ids that cannot be guessed, and requests far past any
// plan's size refused with their memory given back.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "base/atomic_file.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/server_fixture.h"

namespace glean {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::BackgroundPlan;
using ::glean::testing::PlanStream;
using ::glean::testing::ServerTest;
using std::chrono::milliseconds;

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
