#include "sim/replay_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/status_macros.h"
#include "sim/arm_dataset.h"

namespace glean::sim {
namespace {

void PrintSummary(const std::string& what, const ReplaySummary& s) {
  std::printf(
      "%s: %d/%d succeeded (%.1f %%), placement error mean %.3f cm, max %.3f cm; %.1f ms per "
      "episode, %.0fx real time\n",
      what.c_str(), s.successes, s.episodes, 100.0 * s.successes / std::max(1, s.episodes),
      s.mean_placement_error_cm, s.max_placement_error_cm,
      1000 * s.wall_s / std::max(1, s.episodes), s.simulated_s / std::max(s.wall_s, 1e-9));
}

}  // namespace

absl::StatusOr<ReplaySummary> ReplaySplit(const std::string& data_dir, const std::string& split,
                                          const EpisodeOptions& options, bool through_codec) {
  GLEAN_ASSIGN_OR_RETURN(std::vector<ArmSequence> seqs, ReadArmDataset(data_dir, split));
  const ArmModel arm;
  ReplaySummary sum;
  const absl::Time start = absl::Now();
  const models::Codec codec = ArmCodec();
  for (size_t i = 0; i < seqs.size(); ++i) {
    FrameMatrix plan = seqs[i].frames;
    if (through_codec) {
      GLEAN_ASSIGN_OR_RETURN(models::MatR<double> encoded, codec.Encode(plan));
      plan = codec.DecodeExpectation(encoded);
      for (Eigen::Index k = 0; k < plan.rows(); ++k) {
        for (int j = 0; j < kJoints; ++j) {
          plan(k, j) = std::clamp(plan(k, j), arm.joint(j).min_deg, arm.joint(j).max_deg);
        }
        plan(k, kGripperDim) = std::clamp(plan(k, kGripperDim), 0.0, 100.0);
      }
    }
    // A demonstration that recovered from a moved block replays with the same move.
    DemoOptions demo;
    demo.episode = options;
    demo.variation = seqs[i].variation;
    absl::StatusOr<EpisodeReport> r = ExecutePlan(
        arm, seqs[i].scene, plan, ReplayOptions(demo, seqs[i].scene, seqs[i].move_applied));
    if (!r.ok()) {
      return absl::Status(r.status().code(),
                          absl::StrCat(split, " sequence ", i, ": ", r.status().message()));
    }
    ++sum.episodes;
    sum.successes += r->success ? 1 : 0;
    sum.mean_placement_error_cm += r->placement_error_cm;
    sum.max_placement_error_cm = std::max(sum.max_placement_error_cm, r->placement_error_cm);
    sum.simulated_s += r->simulated_time_s;
    if (!r->success) {
      std::printf("%s sequence %zu (block %d onto disc %d) failed, placement error %.2f cm\n",
                  split.c_str(), i, r->task.block, r->task.disc, r->placement_error_cm);
      for (const Failure& f : r->failures) {
        std::printf("  %s: %s\n", FailureName(f.kind), f.description.c_str());
      }
    }
  }
  sum.wall_s = absl::ToDoubleSeconds(absl::Now() - start);
  if (sum.episodes > 0) sum.mean_placement_error_cm /= sum.episodes;
  return sum;
}

absl::Status RunReplay(const ReplayCommand& c) {
  if (c.data_dir.empty()) return absl::InvalidArgumentError("--data is required");
  ReplaySummary all;
  for (const std::string& split : c.splits) {
    if (!std::filesystem::exists(c.data_dir + "/" + split + ".csv")) continue;
    GLEAN_ASSIGN_OR_RETURN(ReplaySummary s,
                           ReplaySplit(c.data_dir, split, c.episode, c.through_codec));
    PrintSummary(split, s);
    all.mean_placement_error_cm += s.mean_placement_error_cm * s.episodes;
    all.episodes += s.episodes;
    all.successes += s.successes;
    all.max_placement_error_cm = std::max(all.max_placement_error_cm, s.max_placement_error_cm);
    all.wall_s += s.wall_s;
    all.simulated_s += s.simulated_s;
  }
  if (all.episodes == 0) {
    return absl::NotFoundError(absl::StrCat("no train.csv or test.csv in ", c.data_dir));
  }
  all.mean_placement_error_cm /= all.episodes;
  PrintSummary("all", all);
  return absl::OkStatus();
}

}  // namespace glean::sim
