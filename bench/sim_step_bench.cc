// glean-sim-step-bench: the latency of one stepped-episode step over loopback, as a controller
// sees it (command sent to frame received), against the real glean-sim serve, without and with
// --real_time. The client keeps up: it sends each command as soon as the previous frame is in.
// Prints the median, p99 and max per mode and the late steps the daemon counted.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/time/clock.h"
#include "base/parse_flags.h"
#include "bench/soak/arm_episodes.h"
#include "client/episode_session.h"
#include "client/simulator_client.h"
#include "tests/testing/daemon_process.h"

ABSL_FLAG(int, episodes, 5, "episodes per mode, each a shipped demonstration of 80 frames");
ABSL_FLAG(std::string, data, GLEAN_SOURCE_DIR "/data/arm_refspread", "the demonstrations");

namespace {

struct Figures {
  std::vector<double> step_ms;
  int late_steps = 0;
  int successes = 0;
};

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

bool RunIn(const std::string& dir, const std::vector<glean::soak::ArmEpisode>& demos,
           const std::vector<std::string>& args, Figures* out);

// Runs the episodes against a glean-sim started with `flags`; false when something failed.
bool Run(const std::vector<glean::soak::ArmEpisode>& demos, const std::vector<std::string>& flags,
         Figures* out) {
  std::vector<std::string> args = {"serve"};
  args.insert(args.end(), flags.begin(), flags.end());
  char dir[] = "/tmp/sim_step_bench_XXXXXX";
  if (::mkdtemp(dir) == nullptr) return false;
  const bool ok = RunIn(dir, demos, args, out);
  // Kept after a failure: the daemon's log is in it.
  if (ok) std::filesystem::remove_all(dir);
  return ok;
}

// Run's episodes, against a glean-sim started with `args` that logs into `dir`.
bool RunIn(const std::string& dir, const std::vector<glean::soak::ArmEpisode>& demos,
           const std::vector<std::string>& args, Figures* out) {
  glean::testing::DaemonProcess daemon(GLEAN_BIN_DIR "/glean-sim", args, dir);
  if (!daemon.ok()) return false;
  absl::StatusOr<std::unique_ptr<glean::client::Simulator>> sim =
      glean::client::Simulator::Connect(daemon.address());
  if (!sim.ok()) return false;
  for (int e = 0; e < absl::GetFlag(FLAGS_episodes); ++e) {
    const glean::soak::ArmEpisode& d = demos[e % demos.size()];
    glean::client::EpisodeSettings settings;
    settings.first_command = d.Commands(0);
    absl::StatusOr<std::unique_ptr<glean::client::EpisodeSession>> session =
        (*sim)->StartEpisode(d.scene, settings);
    if (!session.ok()) return false;
    for (int k = 1; k < d.plan.steps; ++k) {
      const absl::Time sent = absl::Now();
      if (!(*session)->Step(d.Commands(k)).ok()) return false;
      out->step_ms.push_back(absl::ToDoubleMilliseconds(absl::Now() - sent));
    }
    absl::StatusOr<glean::client::EpisodeReport> report = (*session)->Finish();
    if (!report.ok()) return false;
    out->late_steps += report->late_steps;
    out->successes += report->success ? 1 : 0;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  glean::ParseFlags(argc, argv, "glean-sim-step-bench", "glean-sim-step-bench [--episodes 5]");
  absl::StatusOr<std::vector<glean::soak::ArmEpisode>> demos =
      glean::soak::LoadArmEpisodes(absl::GetFlag(FLAGS_data));
  if (!demos.ok() || demos->empty()) {
    std::fprintf(stderr, "glean-sim-step-bench: no demonstrations in %s\n",
                 absl::GetFlag(FLAGS_data).c_str());
    return 1;
  }
  for (const bool real_time : {false, true}) {
    Figures f;
    if (!Run(*demos,
             real_time ? std::vector<std::string>{"--real_time"} : std::vector<std::string>{},
             &f)) {
      std::fprintf(stderr, "glean-sim-step-bench: a run failed\n");
      return 1;
    }
    std::printf(
        "%-12s steps %zu  median %.2f ms  p99 %.2f ms  max %.2f ms  late %d  success %d/%d\n",
        real_time ? "--real_time" : "unpaced", f.step_ms.size(), Quantile(f.step_ms, 0.5),
        Quantile(f.step_ms, 0.99), Quantile(f.step_ms, 1.0), f.late_steps, f.successes,
        absl::GetFlag(FLAGS_episodes));
  }
  return 0;
}
