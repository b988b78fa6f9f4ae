#include "bench/soak/sim_streams.h"

#include <memory>

#include "absl/time/clock.h"
#include "client/episode_session.h"

namespace glean::soak {
namespace {

// One stepped episode: every frame's commands, then the report.
absl::Status RunStepped(client::Simulator* sim, const ArmEpisode& e) {
  client::EpisodeSettings settings;
  settings.first_command = e.Commands(0);
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> session =
      sim->StartEpisode(e.scene, settings);
  if (!session.ok()) return session.status();
  for (int k = 1; k < e.plan.steps; ++k) {
    absl::StatusOr<client::ObservedFrame> frame = (*session)->Step(e.Commands(k));
    if (!frame.ok()) return frame.status();
  }
  return (*session)->Finish().status();
}

}  // namespace

void RunSimStream(client::Simulator* sim, const std::vector<ArmEpisode>& episodes, int stream,
                  const std::atomic<bool>& stop, Recorder* recorder) {
  for (int i = 0; !stop.load(); ++i) {
    const ArmEpisode& e = episodes[static_cast<size_t>(stream + i) % episodes.size()];
    const absl::Time t0 = absl::Now();
    const absl::Status status =
        i % 4 == 3 ? RunStepped(sim, e) : sim->ExecutePlan(e.scene, e.plan).status();
    recorder->Record(CallKind::kPlain, status.code(), absl::ToDoubleSeconds(absl::Now() - t0));
  }
}

}  // namespace glean::soak
