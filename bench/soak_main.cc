// glean-soak: a long run against a real daemon it starts itself on 127.0.0.1 (glean-server with
// the shipped model_repository, or glean-sim serve), with --streams client threads sending plans
// or episodes back to back. Prints one line per --report_every and a summary; exits non-zero on
// an unexpected status, a daemon that died, or RSS growth above --rss_growth_limit.
#include <signal.h>
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/parse_flags.h"
#include "bench/soak/planner_streams.h"
#include "bench/soak/proc_status.h"
#include "bench/soak/sim_streams.h"
#include "bench/soak/soak_recorder.h"
#include "bench/soak/soak_report.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "tests/testing/daemon_process.h"

ABSL_FLAG(std::string, target, "planner",
          "planner (glean-server, streamed plans with some stopped by CancelPlan or a client "
          "drop) or sim (glean-sim serve, ExecutePlan and stepped episodes of the shipped arm "
          "test demonstrations)");
ABSL_FLAG(int, streams, 32, "client threads, each sending plans or episodes back to back");
ABSL_FLAG(double, minutes, 30, "how long the streams send (0.1: six seconds)");
ABSL_FLAG(absl::Duration, report_every, absl::Seconds(30), "one report line per interval");
ABSL_FLAG(std::string, model, "branching_intermediate", "planner: a model of model_repository/");
ABSL_FLAG(int, iterations, 50, "planner: optimiser iterations per plan");
ABSL_FLAG(int, candidates, 8, "planner: candidates per plan");
ABSL_FLAG(std::string, data, GLEAN_SOURCE_DIR "/data/arm",
          "sim: the directory of test.csv and test_scenes.csv (data/arm or data/arm_refspread)");
ABSL_FLAG(double, rss_growth_limit, 0.2,
          "fail when the daemon's median RSS over the last third of the reports exceeds the "
          "median over the second third by more than this fraction (needs 3 reports or more)");

namespace {

using glean::soak::Recorder;

constexpr char kUsage[] =
    "glean-soak --target planner|sim [--streams 32] [--minutes 30] [--report_every 30s]\n"
    "  Starts the daemon on 127.0.0.1 (port 0, a temporary directory) and loads it with\n"
    "  --streams threads until --minutes are up. Exits 1 when any call ends with a status other\n"
    "  than OK (or CANCELLED for a plan the soak stopped itself), when the daemon dies, or when\n"
    "  the daemon's RSS grows: the median RSS of the last third of the reports over the median of\n"
    "  the second third, minus one, above --rss_growth_limit. Exits 2 on bad flags.";

// The daemon of a target, and the stream function that loads it; false (with a message) when
// the target cannot be set up.
struct Target {
  std::string binary;
  std::vector<std::string> flags;
  std::function<void(int stream, const std::atomic<bool>& stop, Recorder*)> stream;
};

// The stream loop of `target` against the daemon at `address`; the connection and the workload
// live in `keep` for the run.
bool ConnectStreams(const std::string& target, const std::string& address,
                    std::shared_ptr<void>* keep, Target* out) {
  if (target == "planner") {
    absl::StatusOr<std::unique_ptr<glean::client::Planner>> planner =
        glean::client::Planner::Connect(address);
    if (!planner.ok()) return false;
    absl::StatusOr<glean::soak::PlannerWorkload> workload = glean::soak::MakePlannerWorkload(
        planner->get(), absl::GetFlag(FLAGS_model), absl::GetFlag(FLAGS_iterations),
        absl::GetFlag(FLAGS_candidates));
    if (!workload.ok()) {
      std::fprintf(stderr, "glean-soak: --model: %s\n", workload.status().ToString().c_str());
      return false;
    }
    auto state = std::make_shared<
        std::pair<std::unique_ptr<glean::client::Planner>, glean::soak::PlannerWorkload>>(
        std::move(*planner), std::move(*workload));
    *keep = state;
    out->stream = [state](int s, const std::atomic<bool>& stop, Recorder* r) {
      glean::soak::RunPlannerStream(state->first.get(), state->second, s, stop, r);
    };
    return true;
  }
  absl::StatusOr<std::unique_ptr<glean::client::Simulator>> sim =
      glean::client::Simulator::Connect(address);
  if (!sim.ok()) return false;
  absl::StatusOr<std::vector<glean::soak::ArmEpisode>> episodes =
      glean::soak::LoadArmEpisodes(absl::GetFlag(FLAGS_data));
  if (!episodes.ok()) {
    std::fprintf(stderr, "glean-soak: --data: %s\n", episodes.status().ToString().c_str());
    return false;
  }
  auto state = std::make_shared<
      std::pair<std::unique_ptr<glean::client::Simulator>, std::vector<glean::soak::ArmEpisode>>>(
      std::move(*sim), std::move(*episodes));
  *keep = state;
  out->stream = [state](int s, const std::atomic<bool>& stop, Recorder* r) {
    glean::soak::RunSimStream(state->first.get(), state->second, s, stop, r);
  };
  return true;
}

// The daemon and its flags for `target`, which must be planner or sim.
Target DaemonOf(const std::string& target, int streams) {
  if (target == "planner") {
    // The queue holds every stream's plan and the streams are one caller with no per-caller
    // limit, so RESOURCE_EXHAUSTED is a finding, not the soak's own doing.
    return {GLEAN_BIN_DIR "/glean-server",
            {"--model_repository=" GLEAN_SOURCE_DIR "/model_repository", "--poll_interval=0",
             absl::StrCat("--queue_capacity=", streams), "--max_plans_per_caller=0"},
            nullptr};
  }
  return {GLEAN_BIN_DIR "/glean-sim", {"serve", absl::StrCat("--max_episodes=", streams)}, nullptr};
}

// The last `n` lines of `text`.
std::string LastLines(const std::string& text, int n) {
  size_t from = text.size();
  for (int i = 0; i <= n && from > 0; ++i) from = text.rfind('\n', from - 1);
  return from == std::string::npos ? text : text.substr(from + 1);
}

}  // namespace

// The run in the order it happens: start the daemon, start the streams, report every interval
// until the time is up or the daemon dies, stop the streams, judge, stop the daemon. Kept in one
// piece (over 80 lines) so the run reads top to bottom.
int main(int argc, char** argv) {
  glean::ParseFlags(argc, argv, "glean-soak", kUsage);
  const std::string target_name = absl::GetFlag(FLAGS_target);
  const int streams = absl::GetFlag(FLAGS_streams);
  const absl::Duration report_every = absl::GetFlag(FLAGS_report_every);
  if (target_name != "planner" && target_name != "sim") {
    std::fprintf(stderr, "glean-soak: --target: '%s'; need planner or sim\n", target_name.c_str());
    return 2;
  }
  if (streams < 1 || report_every <= absl::ZeroDuration() || absl::GetFlag(FLAGS_minutes) <= 0) {
    std::fprintf(stderr,
                 "glean-soak: --streams %d, --report_every %s, --minutes %g; need each > 0\n",
                 streams, absl::FormatDuration(report_every).c_str(), absl::GetFlag(FLAGS_minutes));
    return 2;
  }

  Target target = DaemonOf(target_name, streams);
  char dir_template[] = "/tmp/glean_soak_XXXXXX";
  const std::string dir = ::mkdtemp(dir_template);
  glean::testing::DaemonProcess daemon(target.binary, target.flags, dir);
  absl::StatusOr<pid_t> pid =
      daemon.ok() ? glean::soak::FindChild(target.binary) : absl::UnavailableError("not started");
  std::shared_ptr<void> keep;
  if (!pid.ok() || !ConnectStreams(target_name, daemon.address(), &keep, &target)) {
    std::fprintf(stderr, "glean-soak: %s did not start (%s):\n%s\n", target.binary.c_str(),
                 pid.status().ToString().c_str(), daemon.log().c_str());
    return 1;
  }
  std::printf("glean-soak --target %s --streams %d --minutes %g: %s pid %d on %s, log %s\n",
              target_name.c_str(), streams, absl::GetFlag(FLAGS_minutes), target.binary.c_str(),
              *pid, daemon.address().c_str(), daemon.log_path().c_str());
  std::fflush(stdout);

  Recorder recorder;
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int s = 0; s < streams; ++s) {
    threads.emplace_back([&, s] { target.stream(s, stop, &recorder); });
  }
  const absl::Time start = absl::Now();
  const absl::Time end = start + absl::Minutes(absl::GetFlag(FLAGS_minutes));
  std::vector<double> rss_mb;
  std::vector<glean::soak::ProcStatus> samples;
  bool died = false;
  absl::Time interval_start = start;
  while (!died && absl::Now() < end) {
    const absl::Time report_at = std::min(end, interval_start + report_every);
    while (!died && absl::Now() < report_at) {
      absl::SleepFor(std::min(absl::Milliseconds(200), report_at - absl::Now()));
      died = daemon.Wait(std::chrono::milliseconds(0)) >= 0;
    }
    absl::StatusOr<glean::soak::ProcStatus> status = glean::soak::ReadProcStatus(*pid);
    died = died || !status.ok();
    if (died) break;
    const absl::Time now = absl::Now();
    const glean::soak::Tally interval = recorder.TakeInterval();
    rss_mb.push_back(status->rss_mb);
    samples.push_back(*status);
    std::printf("%s\n", glean::soak::FormatInterval(
                            absl::ToDoubleSeconds(now - start), recorder.Total().done,
                            absl::ToDoubleSeconds(now - interval_start), interval, *status)
                            .c_str());
    std::fflush(stdout);
    interval_start = now;
  }
  stop = true;
  // A dead daemon fails the streams' calls at once; a live one ends each stream's last call.
  for (std::thread& t : threads) t.join();
  const double elapsed_s = absl::ToDoubleSeconds(absl::Now() - start);
  const glean::soak::Tally total = recorder.Total();
  std::printf("%s",
              glean::soak::FormatSummary(target_name, elapsed_s, total, rss_mb, samples).c_str());
  int failed = 0;
  if (died) {
    std::printf("FAIL: %s (pid %d) died; the end of its log %s:\n%s\n", target.binary.c_str(), *pid,
                daemon.log_path().c_str(), LastLines(daemon.log(), 20).c_str());
    ++failed;
  }
  if (total.unexpected_count() > 0) {
    std::printf("FAIL: %d calls ended with an unexpected status: %s\n", total.unexpected_count(),
                glean::soak::FormatCodes(total.unexpected).c_str());
    ++failed;
  }
  const double growth = glean::soak::RssGrowth(rss_mb);
  if (growth > absl::GetFlag(FLAGS_rss_growth_limit)) {
    std::printf("FAIL: rss grew %.1f%%, above --rss_growth_limit %.1f%%\n", growth * 100,
                absl::GetFlag(FLAGS_rss_growth_limit) * 100);
    ++failed;
  }
  if (!died) {
    daemon.Signal(SIGTERM);
    daemon.Wait(std::chrono::milliseconds(60000));
  }
  // A passing run leaves nothing behind; a failing one keeps the daemon's log.
  if (failed == 0) std::filesystem::remove_all(dir);
  std::printf("%s\n", failed == 0 ? "PASS" : "FAIL");
  return failed == 0 ? 0 : 1;
}
