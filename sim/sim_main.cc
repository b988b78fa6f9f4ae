// glean-sim: the arm task's simulator as a command-line tool. Each subcommand is one line of
// kCommands and a function in its own file.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/reflection.h"
#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "base/parse_flags.h"
#include "base/status_macros.h"
#include "rpc/daemon_security.h"
#include "sim/generate_command.h"
#include "sim/render_command.h"
#include "sim/replay_command.h"
#include "sim/service/sim_daemon.h"

ABSL_FLAG(int, train, 120, "generate: training demonstrations");
ABSL_FLAG(int, test, 20, "generate: test demonstrations");
ABSL_FLAG(uint64_t, seed, 0, "generate: the dataset seed (scene seeds derive from it)");
ABSL_FLAG(double, spread_block_x_cm, 3.0,
          "generate: sd of the blocks' x about their nominal place");
ABSL_FLAG(double, spread_block_y_cm, 3.0,
          "generate: sd of the blocks' y about their nominal place");
ABSL_FLAG(double, spread_disc_cm, 3.0,
          "generate: sd of the discs' x and y about their nominal place");
ABSL_FLAG(bool, open_at_disc, true,
          "generate: the demonstrations open the gripper at the disc; false: it stays closed to "
          "the end, as in the reference's demonstrations, and the episode's end releases it");
ABSL_FLAG(double, demo_joint_noise_deg, 0,
          "generate: each demonstration's joint noise sd is uniform in [0, this] deg: noise on "
          "every joint command, drawn per frame, that the next commands recover from");
ABSL_FLAG(double, demo_grasp_offset_cm, 0,
          "generate: each grasp aims off the block's centre along the fingers (x) by a uniform "
          "amount in [-this, this] cm; the carry corrects for the offset it measures");
ABSL_FLAG(double, demo_move_fraction, 0,
          "generate: the share of demonstrations whose task block is moved before the grasp "
          "(the demonstrator follows it)");
ABSL_FLAG(double, demo_move_cm, 0,
          "generate: such a move is uniform in [this/3, this] cm along +y or -y");
ABSL_FLAG(bool, demo_move_away, false,
          "generate: such a move goes along y away from the other block (the other way where it "
          "would leave the table), as glean experiment arm --perturb moves it; false: +y or -y "
          "alike");
ABSL_FLAG(std::string, demo_move_frames, "2-10",
          "generate: the move happens before a frame uniform in this range FIRST-LAST");
ABSL_FLAG(std::string, out, "", "generate: the output directory; render: the SVG to write");
ABSL_FLAG(std::string, data, "", "replay, render: the dataset directory (train.csv, ...)");
ABSL_FLAG(std::string, split, "train", "render: train or test");
ABSL_FLAG(int, index, 0, "render: the sequence to execute and draw");
ABSL_FLAG(bool, through_codec, false,
          "replay: pass each plan through the arm codec (encode, decode by expectation) first");
ABSL_FLAG(double, frame_duration_s, 0.1,
          "generate, replay, render, serve: seconds per plan frame (serve: the default)");
ABSL_FLAG(
    std::string, contact_rule, "slide",
    "generate, replay, render, serve: a step pressing the gripper or a held block down onto a "
    "block's top: slide (lifted onto the top, sideways motion kept) or stall (not taken, "
    "the rule of earlier results; serve: the default of requests that name none)");
ABSL_FLAG(std::string, host, "127.0.0.1",
          "serve: address the gRPC service listens on; beyond loopback it needs TLS and tokens");
ABSL_FLAG(int, port, 50052, "serve: gRPC port (0: any free port)");
ABSL_FLAG(std::string, metrics_address, "127.0.0.1:9465",
          "serve: host:port of the Prometheus /metrics endpoint (port 0: any free port)");
ABSL_FLAG(int, episode_threads, 0, "serve: episodes run at once (0: the cores)");
ABSL_FLAG(int, queue_capacity, 256, "serve: requests that may wait for an episode thread");
ABSL_FLAG(absl::Duration, drain_timeout, absl::Seconds(20),
          "serve: on SIGTERM/SIGINT, how long queued episodes may still run");
ABSL_FLAG(int, max_episodes, 16,
          "serve: stepped episodes (RunEpisode streams) open at once, each on its own thread");
ABSL_FLAG(absl::Duration, episode_idle_timeout, absl::Seconds(30),
          "serve: a stepped episode with no message for this long ends with DEADLINE_EXCEEDED");
ABSL_FLAG(bool, real_time, false,
          "serve: pace stepped episodes to wall-clock time: frame k is answered no earlier than "
          "k frame durations after frame 0; a command arriving after its frame's time is late");
ABSL_FLAG(std::string, port_file, "",
          "serve: once serving, write 'grpc_port=N' and 'metrics_port=N' lines to this file");

namespace {

absl::StatusOr<glean::sim::EpisodeOptions> EpisodeFromFlags() {
  glean::sim::EpisodeOptions o;
  o.frame_duration_s = absl::GetFlag(FLAGS_frame_duration_s);
  ASSIGN_OR_RETURN(o.contact_rule, glean::sim::ParseContactRule(absl::GetFlag(FLAGS_contact_rule),
                                                                "--contact_rule"));
  return o;
}

// INVALID_ARGUMENT naming the first flag given a value (other than its default) that `command`
// does not take. A flag's help starts with the subcommands that take it ("generate, serve: ...");
// the security flags are serve's.
absl::Status CheckFlagsOf(const std::string& command) {
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    const std::string file = flag->Filename();
    const bool security = absl::EndsWith(file, "daemon_security_flags.cc");
    if ((!absl::EndsWith(file, "sim/sim_main.cc") && !security) ||
        flag->CurrentValue() == flag->DefaultValue()) {
      continue;
    }
    const std::string help = flag->Help();
    const std::string owners = security ? "serve" : help.substr(0, help.find(':'));
    const std::vector<std::string> takers = absl::StrSplit(owners, ", ");
    if (std::find(takers.begin(), takers.end(), command) == takers.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--", name, " is not a flag of ", command, " (it is ", owners, "'s)"));
    }
  }
  return absl::OkStatus();
}

struct Subcommand {
  const char* name;
  const char* usage;
  std::function<absl::Status()> run;
};

const std::vector<Subcommand>& Commands() {
  static const std::vector<Subcommand> commands = {
      {"generate",
       "--train 120 --test 20 --seed S --out DIR [--spread_block_x_cm 3 --spread_block_y_cm 3 "
       "--spread_disc_cm 3] [--open_at_disc=false]",
       []() -> absl::Status {
         glean::sim::GenerateCommand c;
         c.train = absl::GetFlag(FLAGS_train);
         c.test = absl::GetFlag(FLAGS_test);
         c.seed = absl::GetFlag(FLAGS_seed);
         c.out_dir = absl::GetFlag(FLAGS_out);
         c.spread.block_x_cm = absl::GetFlag(FLAGS_spread_block_x_cm);
         c.spread.block_y_cm = absl::GetFlag(FLAGS_spread_block_y_cm);
         c.spread.disc_cm = absl::GetFlag(FLAGS_spread_disc_cm);
         ASSIGN_OR_RETURN(c.demo.episode, EpisodeFromFlags());
         c.demo.open_at_disc = absl::GetFlag(FLAGS_open_at_disc);
         c.variation.joint_noise_deg = absl::GetFlag(FLAGS_demo_joint_noise_deg);
         c.variation.grasp_offset_cm = absl::GetFlag(FLAGS_demo_grasp_offset_cm);
         c.variation.move_fraction = absl::GetFlag(FLAGS_demo_move_fraction);
         c.variation.move_cm = absl::GetFlag(FLAGS_demo_move_cm);
         c.variation.move_away = absl::GetFlag(FLAGS_demo_move_away);
         const std::string frames = absl::GetFlag(FLAGS_demo_move_frames);
         const std::vector<std::string> range = absl::StrSplit(frames, '-');
         if (range.size() != 2 || !absl::SimpleAtoi(range[0], &c.variation.move_first_frame) ||
             !absl::SimpleAtoi(range[1], &c.variation.move_last_frame)) {
           return absl::InvalidArgumentError(absl::StrCat(
               "--demo_move_frames = \"", absl::CEscape(frames), "\"; need FIRST-LAST, e.g. 2-10"));
         }
         return glean::sim::RunGenerate(c);
       }},
      {"replay", "--data DIR [--through_codec]",
       []() -> absl::Status {
         glean::sim::ReplayCommand c;
         c.data_dir = absl::GetFlag(FLAGS_data);
         ASSIGN_OR_RETURN(c.episode, EpisodeFromFlags());
         c.through_codec = absl::GetFlag(FLAGS_through_codec);
         return glean::sim::RunReplay(c);
       }},
      {"render", "--data DIR [--split train|test] --index N --out FILE.svg",
       []() -> absl::Status {
         glean::sim::RenderCommand c;
         c.data_dir = absl::GetFlag(FLAGS_data);
         c.split = absl::GetFlag(FLAGS_split);
         c.index = absl::GetFlag(FLAGS_index);
         c.out_path = absl::GetFlag(FLAGS_out);
         ASSIGN_OR_RETURN(c.episode, EpisodeFromFlags());
         return glean::sim::RunRender(c);
       }},
      {"serve",
       "[--port 50052] [--metrics_address 127.0.0.1:9465] [--episode_threads N] "
       "[--max_episodes 16] [--episode_idle_timeout 30s] [--real_time] [--contact_rule "
       "slide|stall]",
       []() -> absl::Status {
         glean::sim::SimDaemonOptions o;
         o.host = absl::GetFlag(FLAGS_host);
         o.port = absl::GetFlag(FLAGS_port);
         o.metrics_address = absl::GetFlag(FLAGS_metrics_address);
         o.episode_threads = absl::GetFlag(FLAGS_episode_threads);
         o.queue_capacity = absl::GetFlag(FLAGS_queue_capacity);
         o.drain_timeout = absl::GetFlag(FLAGS_drain_timeout);
         o.port_file = absl::GetFlag(FLAGS_port_file);
         o.max_episodes = absl::GetFlag(FLAGS_max_episodes);
         o.service.episode_idle_timeout = absl::GetFlag(FLAGS_episode_idle_timeout);
         o.service.real_time = absl::GetFlag(FLAGS_real_time);
         ASSIGN_OR_RETURN(o.service.demo.episode, EpisodeFromFlags());
         o.security = glean::rpc::DaemonSecurityFromFlags();
         o.version = GLEAN_VERSION;
         return glean::sim::RunServe(o);
       }},
  };
  return commands;
}

}  // namespace

int main(int argc, char** argv) {
  std::string usage = "glean-sim <command> [flags]";
  for (const Subcommand& c : Commands()) absl::StrAppend(&usage, "\n  ", c.name, "  ", c.usage);
  std::vector<char*> args = glean::ParseFlags(argc, argv, "glean-sim", usage);
  if (args.size() != 2) {
    std::fprintf(stderr, "%s\n", usage.c_str());
    return 2;
  }
  for (const Subcommand& c : Commands()) {
    if (args[1] != std::string(c.name)) continue;
    const absl::Status status = [&] {
      absl::Status flags = CheckFlagsOf(c.name);
      return flags.ok() ? c.run() : flags;
    }();
    if (status.ok()) return 0;
    std::fprintf(stderr, "glean-sim %s: %s\n", c.name, std::string(status.message()).c_str());
    return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  std::fprintf(stderr, "glean-sim: unknown command '%s'\n%s\n", args[1], usage.c_str());
  return 2;
}
