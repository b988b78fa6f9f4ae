// `glean-sim serve`: its flags (its own and those both daemons share, rpc/daemon_flags.h), and the
// daemon run with the wiring both daemons share (rpc/run_daemon.h).
#include <memory>

#include "flags/flag_types.h"
#include "rpc/daemon_flags.h"
#include "rpc/run_daemon.h"
#include "sim/service/sim_daemon.h"
#include "sim/sim_flags.h"

namespace glean::sim {
namespace {

struct ServeFlags {
  SimDaemonOptions daemon;
  EpisodeFlags episode;
};

int RunServeFlags(ServeFlags& f) {
  if (absl::Status s = ApplyEpisodeFlags(f.episode, &f.daemon.service.demo.episode); !s.ok()) {
    return ExitCode("serve", s);
  }
  return rpc::RunDaemon("glean-sim", f.daemon.version,
                        [&f]() -> absl::StatusOr<std::unique_ptr<rpc::Daemon>> {
                          return SimDaemon::Start(f.daemon);
                        });
}

}  // namespace

flags::Subcommand AddServe(CLI::App* parent) {
  auto f = std::make_shared<ServeFlags>();
  SimDaemonOptions& o = f->daemon;
  o.version = GLEAN_VERSION;
  CLI::App* app = parent->add_subcommand(
      "serve", "The Simulator gRPC service: plan execution, demonstrations, stepped episodes");
  app->add_option("--episode_threads", o.episode_threads, "episodes run at once (0: the cores)")
      ->capture_default_str();
  app->add_option("--queue_capacity", o.queue_capacity,
                  "requests that may wait for an episode thread")
      ->capture_default_str();
  flags::AddDuration(app, "--drain_timeout", &o.drain_timeout,
                     "on SIGTERM/SIGINT, how long queued episodes may still run");
  app->add_option("--max_episodes", o.max_episodes,
                  "stepped episodes (RunEpisode streams) open at once, each on its own thread")
      ->capture_default_str();
  flags::AddDuration(app, "--episode_idle_timeout", &o.service.episode_idle_timeout,
                     "a stepped episode with no message for this long ends with DEADLINE_EXCEEDED");
  app->add_flag("--real_time", o.service.real_time,
                "pace stepped episodes to wall-clock time: frame k is answered no earlier than k "
                "frame durations after frame 0; a command arriving after its frame's time is late");
  AddEpisodeFlags(app, &f->episode, "; the default of requests that name none");
  rpc::AddDaemonFlags(app, &o.ports);
  return {app, [f] { return RunServeFlags(*f); }};
}

}  // namespace glean::sim
