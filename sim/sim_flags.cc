#include "sim/sim_flags.h"

#include <cstdio>

#include "sim/simulation.h"

namespace glean::sim {

void AddEpisodeFlags(CLI::App* app, EpisodeFlags* flags, const std::string& what) {
  app->add_option("--frame_duration_s", flags->frame_duration_s, "seconds per plan frame" + what)
      ->capture_default_str();
  app->add_option("--contact_rule", flags->contact_rule,
                  "a step pressing the gripper or a held block down onto a block's top: slide "
                  "(lifted onto the top, sideways motion kept) or stall (not taken, the rule of "
                  "earlier results)" +
                      what)
      ->capture_default_str();
}

absl::Status ApplyEpisodeFlags(const EpisodeFlags& flags, EpisodeOptions* options) {
  options->frame_duration_s = flags.frame_duration_s;
  absl::StatusOr<ContactRule> rule = ParseContactRule(flags.contact_rule, "--contact_rule");
  if (!rule.ok()) return rule.status();
  options->contact_rule = *rule;
  return absl::OkStatus();
}

int ExitCode(const std::string& command, const absl::Status& status) {
  if (status.ok()) return 0;
  std::fprintf(stderr, "glean-sim %s: %s\n", command.c_str(),
               std::string(status.message()).c_str());
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

}  // namespace glean::sim
