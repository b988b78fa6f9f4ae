#include "bench/soak/sim_streams.h"

#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/episode_session.h"
#include "sim/arm_dataset.h"

namespace glean::soak {
namespace {

// The 8 commanded values (joints and gripper) of frame `k`.
std::vector<double> Commands(const client::Trajectory& plan, int k) {
  std::vector<double> c(8);
  for (int j = 0; j < 8; ++j) c[j] = plan.at(k, j);
  return c;
}

// One stepped episode: every frame's commands, then the report.
absl::Status RunStepped(client::Simulator* sim, const SimEpisode& e) {
  client::EpisodeSettings settings;
  settings.first_command = Commands(e.plan, 0);
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> session =
      sim->StartEpisode(e.scene, settings);
  if (!session.ok()) return session.status();
  for (int k = 1; k < e.plan.steps; ++k) {
    absl::StatusOr<client::ObservedFrame> frame = (*session)->Step(Commands(e.plan, k));
    if (!frame.ok()) return frame.status();
  }
  return (*session)->Finish().status();
}

}  // namespace

absl::StatusOr<std::vector<SimEpisode>> LoadSimEpisodes(const std::string& dir) {
  absl::StatusOr<std::vector<sim::ArmSequence>> demos = sim::ReadArmDataset(dir, "test");
  if (!demos.ok()) return demos.status();
  if (demos->empty()) return absl::NotFoundError(absl::StrCat("data: no demonstrations in ", dir));
  std::vector<SimEpisode> out;
  for (const sim::ArmSequence& d : *demos) {
    SimEpisode e;
    for (const auto& b : d.scene.block_xy_cm) e.scene.blocks_cm.emplace_back(b.x(), b.y());
    for (const auto& c : d.scene.disc_xy_cm) e.scene.discs_cm.emplace_back(c.x(), c.y());
    e.scene.task_block = d.scene.task.block;
    e.scene.task_disc = d.scene.task.disc;
    e.plan.steps = static_cast<int>(d.frames.rows());
    for (int j = 0; j < d.frames.cols(); ++j) {
      e.plan.names.push_back(absl::StrCat("d", j));
      e.plan.units.push_back("");
    }
    for (int k = 0; k < d.frames.rows(); ++k) {
      for (int j = 0; j < d.frames.cols(); ++j) e.plan.values.push_back(d.frames(k, j));
    }
    out.push_back(std::move(e));
  }
  return out;
}

void RunSimStream(client::Simulator* sim, const std::vector<SimEpisode>& episodes, int stream,
                  const std::atomic<bool>& stop, Recorder* recorder) {
  for (int i = 0; !stop.load(); ++i) {
    const SimEpisode& e = episodes[static_cast<size_t>(stream + i) % episodes.size()];
    const absl::Time t0 = absl::Now();
    const absl::Status status =
        i % 4 == 3 ? RunStepped(sim, e) : sim->ExecutePlan(e.scene, e.plan).status();
    recorder->Record(CallKind::kPlain, status.code(), absl::ToDoubleSeconds(absl::Now() - t0));
  }
}

}  // namespace glean::soak
