// glean-fleet-bench: a fleet of robots on one glean-server. It opens control sessions on the
// real daemon over loopback (its own, or --server's), one after another first (the time from
// ControlStart to the first command, what a robot waits for before it moves), then for each
// fleet size N of --sessions opens N sessions and steps them all at --rate_hz, their frames
// spread evenly over the period as independent robots' are. Each session is a perfect executor:
// frame t + 1 as observed is the command it was sent for it, so no simulator runs. Per N: steps/s,
// the server's step time and the round trip (p50, p99), and the deadline misses, a reply that
// came after the session's next frame was due.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/blocking_counter.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "base/parse_flags.h"
#include "bench/percentile.h"
#include "client/control_session.h"
#include "client/planner_client.h"
#include "models/csv.h"
#include "tests/testing/daemon_process.h"

ABSL_FLAG(std::string, model, "arm", "a model of model_repository/ (the served name)");
ABSL_FLAG(std::string, test, GLEAN_SOURCE_DIR "/data/arm_refspread/test.csv",
          "demonstrations whose frame 0 and last frame are the sessions' first frames and goals");
// Flag defaults are single macro arguments: a braced list would split into several.
const std::vector<std::string> kFleetSizes = {"1", "2", "4", "8", "16", "32"};
ABSL_FLAG(std::vector<std::string>, sessions, kFleetSizes,
          "fleet sizes, comma-separated; each runs on its own");
ABSL_FLAG(double, rate_hz, 10, "frames per second of every session");
ABSL_FLAG(int, frames, 0, "observations per session (0: every frame of the episode)");
ABSL_FLAG(int, step_iterations, 0, "iterations of every step after the first (0: the model's)");
ABSL_FLAG(int, openings, 10, "sessions opened one at a time first, for the time to first command");
ABSL_FLAG(std::string, warm_start, "",
          "the sessions' first plans: true, false, or empty for the model's defaults");
ABSL_FLAG(std::string, server, "", "host:port of a running glean-server; empty: start one");
ABSL_FLAG(std::string, model_repository, GLEAN_SOURCE_DIR "/model_repository",
          "the repository of the glean-server this bench starts");
ABSL_FLAG(std::vector<std::string>, server_flags, {},
          "more flags for the glean-server this bench starts, comma-separated");

namespace {

using glean::bench::Percentile;

using glean::client::ControlSession;
using glean::client::ControlSettings;
using glean::client::ControlStep;
using glean::client::Planner;

struct Scene {
  std::vector<double> first_frame, goal;
};

// Frame 0 and the goal dims of the last frame of every demonstration.
std::vector<Scene> ReadScenes(const std::string& path, const glean::client::ModelInfo& model) {
  std::vector<Scene> scenes;
  absl::StatusOr<std::vector<glean::models::Trajectory>> demos =
      glean::models::ReadSequencesCsv(path);
  if (!demos.ok()) {
    std::fprintf(stderr, "--test: %s\n", std::string(demos.status().message()).c_str());
    return scenes;
  }
  for (const glean::models::Trajectory& d : *demos) {
    Scene s;
    for (int j = 0; j < d.cols(); ++j) s.first_frame.push_back(d(0, j));
    for (int g : model.goal_dims) s.goal.push_back(d(d.rows() - 1, g));
    scenes.push_back(std::move(s));
  }
  return scenes;
}

ControlSettings Settings(const std::string& model, const Scene& scene, uint64_t seed,
                         absl::Duration period) {
  ControlSettings s;
  s.model = model;
  s.first_frame = scene.first_frame;
  s.goal = scene.goal;
  s.options.seed = seed;
  const std::string warm = absl::GetFlag(FLAGS_warm_start);
  if (!warm.empty()) s.options.warm_start = warm == "true";
  s.step_iterations = absl::GetFlag(FLAGS_step_iterations);
  s.step_deadline = period;
  return s;
}

// What one session measured.
struct SessionFigures {
  double first_command_s = 0;
  std::vector<double> step_s, round_trip_s;
  int misses = 0;
  std::string error;
};

// Steps an open session at the fleet's rate from `t0 + offset`, observation k due at
// t0 + offset + k * period; a late reply sends the next observation at once.
void Drive(ControlSession* session, absl::Time t0, absl::Duration offset, absl::Duration period,
           int frames, SessionFigures* f) {
  for (int k = 1; k <= frames; ++k) {
    const absl::Time due = t0 + offset + k * period;
    absl::SleepFor(due - absl::Now());
    const ControlStep& last = session->last_step();
    if (last.commands.steps == 0) break;  // the episode's last frame has been observed
    const std::vector<double> frame(last.commands.values.begin(),
                                    last.commands.values.begin() + last.commands.names.size());
    const absl::Time sent = absl::Now();
    absl::StatusOr<ControlStep> step = session->Observe(frame);
    const absl::Time back = absl::Now();
    if (!step.ok()) {
      f->error = std::string(step.status().message());
      return;
    }
    f->step_s.push_back(step->step_time_s);
    f->round_trip_s.push_back(absl::ToDoubleSeconds(back - sent));
    if (back > due + period) ++f->misses;
  }
  if (absl::Status s = session->Finish(); !s.ok()) f->error = std::string(s.message());
}

// N sessions: all opened first (their first plans), then stepped together; the stepping's wall
// time in `stepping_s`.
std::vector<SessionFigures> RunFleet(Planner* planner, const std::string& model,
                                     const std::vector<Scene>& scenes, int n, int frames,
                                     absl::Duration period, double* stepping_s) {
  std::vector<SessionFigures> figures(n);
  std::vector<std::thread> threads;
  absl::BlockingCounter opened(n);
  absl::Notification go;
  absl::Time t0;  // written before go is notified, read after
  for (int i = 0; i < n; ++i) {
    threads.emplace_back([&, i] {
      const absl::Time start = absl::Now();
      absl::StatusOr<std::unique_ptr<ControlSession>> s =
          planner->StartControl(Settings(model, scenes[i % scenes.size()], 1000 + i, period));
      figures[i].first_command_s = absl::ToDoubleSeconds(absl::Now() - start);
      if (!s.ok()) figures[i].error = std::string(s.status().message());
      opened.DecrementCount();
      go.WaitForNotification();
      if (s.ok()) Drive(s->get(), t0, period * i / n, period, frames, &figures[i]);
    });
  }
  opened.Wait();
  t0 = absl::Now();
  go.Notify();
  for (std::thread& t : threads) t.join();
  *stepping_s = absl::ToDoubleSeconds(absl::Now() - t0);
  return figures;
}

}  // namespace

int main(int argc, char** argv) {
  glean::ParseFlags(argc, argv, "glean-fleet-bench",
                    "glean-fleet-bench [--model arm] [--sessions 1,2,4,8,16,32] [--rate_hz 10]");
  const std::string model = absl::GetFlag(FLAGS_model);
  const absl::Duration period = absl::Seconds(1 / absl::GetFlag(FLAGS_rate_hz));
  std::vector<int> fleet;
  for (const std::string& s : absl::GetFlag(FLAGS_sessions)) {
    int n = 0;
    if (!absl::SimpleAtoi(s, &n) || n < 1 || n > 256) {
      std::fprintf(stderr, "--sessions: '%s' is not a fleet size in 1..256\n", s.c_str());
      return 2;
    }
    fleet.push_back(n);
  }
  const int largest = *std::max_element(fleet.begin(), fleet.end());
  const std::string warm = absl::GetFlag(FLAGS_warm_start);
  if (!warm.empty() && warm != "true" && warm != "false") {
    std::fprintf(stderr, "--warm_start: '%s'; need true, false or empty\n", warm.c_str());
    return 2;
  }

  std::unique_ptr<glean::testing::DaemonProcess> daemon;
  std::string address = absl::GetFlag(FLAGS_server);
  std::string dir;
  if (address.empty()) {
    std::string dir_template = "/tmp/glean_fleet_XXXXXX";
    dir = ::mkdtemp(dir_template.data());
    std::vector<std::string> flags = {
        "--model_repository=" + absl::GetFlag(FLAGS_model_repository), "--poll_interval=0",
        // Room for sessions the server is still closing.
        absl::StrCat("--max_sessions=", largest + absl::GetFlag(FLAGS_openings) + 1)};
    for (const std::string& f : absl::GetFlag(FLAGS_server_flags)) flags.push_back(f);
    daemon =
        std::make_unique<glean::testing::DaemonProcess>(GLEAN_BIN_DIR "/glean-server", flags, dir);
    if (!daemon->ok()) {
      std::fprintf(stderr, "glean-server did not start:\n%s\n", daemon->log().c_str());
      return 1;
    }
    address = daemon->address();
  }
  absl::StatusOr<std::unique_ptr<Planner>> planner = Planner::Connect(address, {});
  if (!planner.ok()) return 1;
  absl::StatusOr<glean::client::ModelInfo> info = (*planner)->GetModel(model);
  if (!info.ok()) {
    std::fprintf(stderr, "--model: %s\n", std::string(info.status().message()).c_str());
    return 1;
  }
  const std::vector<Scene> scenes = ReadScenes(absl::GetFlag(FLAGS_test), *info);
  if (scenes.empty()) return 1;
  const int frames =
      absl::GetFlag(FLAGS_frames) > 0 ? absl::GetFlag(FLAGS_frames) : info->timesteps - 1;
  int failures = 0;

  // One robot at a time: what each waits before it moves.
  std::vector<double> first;
  for (int i = 0; i < absl::GetFlag(FLAGS_openings); ++i) {
    const absl::Time start = absl::Now();
    absl::StatusOr<std::unique_ptr<ControlSession>> s =
        (*planner)->StartControl(Settings(model, scenes[i % scenes.size()], i, period));
    if (!s.ok()) {
      std::fprintf(stderr, "opening %d: %s\n", i, std::string(s.status().message()).c_str());
      ++failures;
      continue;
    }
    first.push_back(absl::ToDoubleSeconds(absl::Now() - start));
    (*s)->Cancel();
  }
  const int step_iterations = absl::GetFlag(FLAGS_step_iterations) > 0
                                  ? absl::GetFlag(FLAGS_step_iterations)
                                  : info->default_step_iterations;
  std::printf(
      "fleet of %s v%lld at %g Hz, %d frames per session, %d iterations per step, "
      "warm_start %s\n",
      model.c_str(), static_cast<long long>(info->version), absl::GetFlag(FLAGS_rate_hz), frames,
      step_iterations,
      absl::GetFlag(FLAGS_warm_start).empty() ? "as the model's defaults"
                                              : absl::GetFlag(FLAGS_warm_start).c_str());
  if (!first.empty()) {
    std::printf(
        "ControlStart to first command, one session at a time (%zu): p50 %.0f ms, "
        "p90 %.0f ms, max %.0f ms\n",
        first.size(), Percentile(first, 0.5) * 1e3, Percentile(first, 0.9) * 1e3,
        Percentile(first, 1.0) * 1e3);
  }

  std::printf(
      "| sessions | steps/s | step p50 / p99 ms | round trip p50 / p99 ms | deadline misses | "
      "first command p50 / max ms | errors |\n|---|---|---|---|---|---|---|\n");
  for (int n : fleet) {
    double wall_s = 0;
    const std::vector<SessionFigures> figures =
        RunFleet(planner->get(), model, scenes, n, frames, period, &wall_s);
    std::vector<double> step, round_trip, opening;
    int misses = 0, errors = 0;
    for (const SessionFigures& f : figures) {
      step.insert(step.end(), f.step_s.begin(), f.step_s.end());
      round_trip.insert(round_trip.end(), f.round_trip_s.begin(), f.round_trip_s.end());
      opening.push_back(f.first_command_s);
      misses += f.misses;
      if (!f.error.empty()) {
        ++errors;
        std::fprintf(stderr, "%d sessions: %s\n", n, f.error.c_str());
      }
    }
    failures += errors;
    std::printf("| %d | %.0f | %.1f / %.1f | %.1f / %.1f | %d of %zu | %.0f / %.0f | %d |\n", n,
                step.size() / wall_s, Percentile(step, 0.5) * 1e3, Percentile(step, 0.99) * 1e3,
                Percentile(round_trip, 0.5) * 1e3, Percentile(round_trip, 0.99) * 1e3, misses,
                step.size(), Percentile(opening, 0.5) * 1e3, Percentile(opening, 1.0) * 1e3,
                errors);
    std::fflush(stdout);
  }
  if (daemon != nullptr) {
    daemon->Signal(SIGTERM);
    daemon->Wait(std::chrono::milliseconds(60000));
    // Kept after a failure: the daemon's log is in it.
    if (failures == 0) std::filesystem::remove_all(dir);
  }
  return failures == 0 ? 0 : 1;
}
