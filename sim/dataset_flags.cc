// The dataset subcommands of glean-sim: generate, replay and render, each with its own flags.
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/status_macros.h"
#include "flags/flag_types.h"
#include "sim/generate_command.h"
#include "sim/render_command.h"
#include "sim/replay_command.h"
#include "sim/sim_flags.h"

namespace glean::sim {
namespace {

struct GenerateFlags {
  GenerateCommand command;
  EpisodeFlags episode;
  std::string move_frames = "2-10";
};

absl::Status RunGenerateFlags(GenerateFlags& f) {
  GenerateCommand& c = f.command;
  GLEAN_RETURN_IF_ERROR(ApplyEpisodeFlags(f.episode, &c.demo.episode));
  const std::vector<std::string> range = absl::StrSplit(f.move_frames, '-');
  if (range.size() != 2 || !absl::SimpleAtoi(range[0], &c.variation.move_first_frame) ||
      !absl::SimpleAtoi(range[1], &c.variation.move_last_frame)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--demo_move_frames = \"", absl::CEscape(f.move_frames), "\"; need FIRST-LAST, e.g. 2-10"));
  }
  return RunGenerate(c);
}

}  // namespace

flags::Subcommand AddGenerate(CLI::App* parent) {
  auto f = std::make_shared<GenerateFlags>();
  GenerateCommand& c = f->command;
  CLI::App* app = parent->add_subcommand(
      "generate", "Demonstration datasets of the arm task: train and test splits in --out");
  app->add_option("--train", c.train, "training demonstrations")->capture_default_str();
  app->add_option("--test", c.test, "test demonstrations")->capture_default_str();
  app->add_option("--seed", c.seed, "the dataset seed (scene seeds derive from it)")
      ->check(flags::NotNegative())
      ->capture_default_str();
  app->add_option("--out", c.out_dir, "the output directory");
  app->add_option("--spread_block_x_cm", c.spread.block_x_cm,
                  "sd of the blocks' x about their nominal place")
      ->capture_default_str();
  app->add_option("--spread_block_y_cm", c.spread.block_y_cm,
                  "sd of the blocks' y about their nominal place")
      ->capture_default_str();
  app->add_option("--spread_disc_cm", c.spread.disc_cm,
                  "sd of the discs' x and y about their nominal place")
      ->capture_default_str();
  app->add_flag("--open_at_disc", c.demo.open_at_disc,
                "the demonstrations open the gripper at the disc (default); "
                "--open_at_disc=false: it stays closed to the end, as in the reference's "
                "demonstrations, and the episode's end releases it");
  AddEpisodeFlags(app, &f->episode, "");
  const char* kVariation = "Variation";
  app->add_option("--demo_joint_noise_deg", c.variation.joint_noise_deg,
                  "each demonstration's joint noise sd is uniform in [0, this] deg: noise on "
                  "every joint command, drawn per frame, that the next commands recover from")
      ->capture_default_str()
      ->group(kVariation);
  app->add_option("--demo_grasp_offset_cm", c.variation.grasp_offset_cm,
                  "each grasp aims off the block's centre along the fingers (x) by a uniform "
                  "amount in [-this, this] cm; the carry corrects for the offset it measures")
      ->capture_default_str()
      ->group(kVariation);
  app->add_option("--demo_move_fraction", c.variation.move_fraction,
                  "the share of demonstrations whose task block is moved before the grasp (the "
                  "demonstrator follows it)")
      ->capture_default_str()
      ->group(kVariation);
  app->add_option("--demo_move_cm", c.variation.move_cm,
                  "such a move is uniform in [this/3, this] cm along +y or -y")
      ->capture_default_str()
      ->group(kVariation);
  app->add_flag("--demo_move_away", c.variation.move_away,
                "such a move goes along y away from the other block (the other way where it "
                "would leave the table), as glean experiment arm --perturb moves it; without it "
                "+y or -y alike")
      ->group(kVariation);
  app->add_option("--demo_move_frames", f->move_frames,
                  "the move happens before a frame uniform in this range FIRST-LAST")
      ->capture_default_str()
      ->group(kVariation);
  return {app, [f] { return ExitCode("generate", RunGenerateFlags(*f)); }};
}

flags::Subcommand AddReplay(CLI::App* parent) {
  auto c = std::make_shared<ReplayCommand>();
  auto episode = std::make_shared<EpisodeFlags>();
  CLI::App* app = parent->add_subcommand(
      "replay", "Executes every sequence of a dataset in the simulation and scores it");
  app->add_option("--data", c->data_dir, "the dataset directory (train.csv, ...)");
  app->add_flag("--through_codec", c->through_codec,
                "pass each plan through the arm codec (encode, decode by expectation) first");
  AddEpisodeFlags(app, episode.get(), "");
  return {app, [c, episode] {
            const absl::Status s = ApplyEpisodeFlags(*episode, &c->episode);
            return ExitCode("replay", s.ok() ? RunReplay(*c) : s);
          }};
}

flags::Subcommand AddRender(CLI::App* parent) {
  auto c = std::make_shared<RenderCommand>();
  auto episode = std::make_shared<EpisodeFlags>();
  CLI::App* app =
      parent->add_subcommand("render", "Executes one sequence of a dataset and draws it as SVG");
  app->add_option("--data", c->data_dir, "the dataset directory (train.csv, ...)");
  app->add_option("--split", c->split, "train or test")->capture_default_str();
  app->add_option("--index", c->index, "the sequence to execute and draw")->capture_default_str();
  app->add_option("--out", c->out_path, "the SVG to write");
  AddEpisodeFlags(app, episode.get(), "");
  return {app, [c, episode] {
            const absl::Status s = ApplyEpisodeFlags(*episode, &c->episode);
            return ExitCode("render", s.ok() ? RunRender(*c) : s);
          }};
}

}  // namespace glean::sim
