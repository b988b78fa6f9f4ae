#include "sim/generate_command.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"

namespace glean::sim {
namespace {

// The glean-sim generate command line that makes this dataset again.
std::string GenerationRecipe(const GenerateCommand& c) {
  std::string out = absl::StrFormat(
      "# glean-sim generate: the command that made this dataset; run again, it gives the same "
      "files\nglean-sim generate --train %d --test %d --seed %d --spread_block_x_cm %.15g "
      "--spread_block_y_cm %.15g --spread_disc_cm %.15g --open_at_disc=%s --contact_rule %s",
      c.train, c.test, c.seed, c.spread.block_x_cm, c.spread.block_y_cm, c.spread.disc_cm,
      c.demo.open_at_disc ? "true" : "false", ContactRuleName(c.demo.episode.contact_rule));
  const DemoVariationRanges& v = c.variation;
  if (v.any()) {
    absl::StrAppendFormat(
        &out,
        " --demo_joint_noise_deg %.15g --demo_grasp_offset_cm %.15g "
        "--demo_move_fraction %.15g --demo_move_cm %.15g --demo_move_frames %d-%d",
        v.joint_noise_deg, v.grasp_offset_cm, v.move_fraction, v.move_cm, v.move_first_frame,
        v.move_last_frame);
    if (v.move_away) absl::StrAppend(&out, " --demo_move_away");
  }
  absl::StrAppend(&out, " --out DIR\n");
  return out;
}

}  // namespace

absl::StatusOr<std::vector<ArmSequence>> GenerateSplit(const ArmModel& arm, uint64_t seed,
                                                       int split, int count,
                                                       const SceneSpread& spread,
                                                       const DemoOptions& demo, int* rejected,
                                                       const DemoVariationRanges& variation) {
  std::vector<ArmSequence> out;
  const absl::Time start = absl::Now();
  for (int i = 0; i < count; ++i) {
    GLEAN_ASSIGN_OR_RETURN(GeneratedSequence g, GenerateSequence(arm, seed, split, i, spread, demo,
                                                                 rejected, variation));
    out.push_back(std::move(g.sequence));
    if ((i + 1) % 10 == 0 || i + 1 == count) {
      const double s = absl::ToDoubleSeconds(absl::Now() - start);
      std::fprintf(stderr, "%s: %d/%d demonstrations, %.1f/s, %d scenes redrawn\n",
                   split == 0 ? "train" : "test", i + 1, count, (i + 1) / std::max(s, 1e-9),
                   *rejected);
    }
  }
  return out;
}

absl::Status RunGenerate(const GenerateCommand& c) {
  if (c.train < 0 || c.test < 0 || c.train + c.test == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--train ", c.train, " --test ", c.test, ": need counts >= 0, not both 0"));
  }
  if (c.out_dir.empty()) return absl::InvalidArgumentError("--out is required");
  GLEAN_RETURN_IF_ERROR(ValidateSceneSpread(c.spread));
  GLEAN_RETURN_IF_ERROR(ValidateDemoVariationRanges(c.variation, c.demo.episode.frames));
  const ArmModel arm;
  const std::pair<const char*, int> splits[] = {{"train", c.train}, {"test", c.test}};
  for (int split = 0; split < 2; ++split) {
    if (splits[split].second == 0) continue;
    int rejected = 0;
    GLEAN_ASSIGN_OR_RETURN(std::vector<ArmSequence> seqs,
                           GenerateSplit(arm, c.seed, split, splits[split].second, c.spread, c.demo,
                                         &rejected, c.variation));
    GLEAN_RETURN_IF_ERROR(WriteArmDataset(c.out_dir, splits[split].first, seqs));
    int grasp_lo = 1 << 30, grasp_hi = -1, end_lo = 1 << 30, end_hi = -1;
    for (const ArmSequence& s : seqs) {
      grasp_lo = std::min(grasp_lo, s.grasp_frame), grasp_hi = std::max(grasp_hi, s.grasp_frame);
      end_lo = std::min(end_lo, s.last_moving_frame);
      end_hi = std::max(end_hi, s.last_moving_frame);
    }
    std::printf(
        "%s: %zu sequences in %s/%s.{csv,npy} and %s_scenes.csv; grasp at frames %d-%d, "
        "movement ends at frames %d-%d; %d scenes redrawn\n",
        splits[split].first, seqs.size(), c.out_dir.c_str(), splits[split].first,
        splits[split].first, grasp_lo, grasp_hi, end_lo, end_hi, rejected);
  }
  return WriteFileAtomically(c.out_dir + "/generation.txt", GenerationRecipe(c));
}

}  // namespace glean::sim
