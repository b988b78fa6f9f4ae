// The command lines of the project's binaries as a user types them: --help lists each binary's
// (and each subcommand's) own flags, --version names the version and the revision, and a flag a
// subcommand does not declare, or a bad value, is refused with exit code 2, named in one line.
// glean, glean-server and glean-sim parse the same way (flags/parse_command_line.h).
#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "gtest/gtest.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::Finished;

// `binary args...`, its output in a log file of its own, in a directory of this process's (ctest
// runs the tests of this file in parallel processes).
Finished RunCommand(const std::string& binary, const std::vector<std::string>& args) {
  static const std::string dir = ::glean::testing::MakeTempDir("cli_flags_");
  static int n = 0;
  return ::glean::testing::RunBinary(binary, args, dir + "/" + std::to_string(n++) + ".log");
}

TEST(HelpTest, EveryBinaryListsItsFlags) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> flags = {
      {"glean", {"train", "generate", "plan", "experiment", "health", "--version"}},
      {"glean-server",
       {"--model_repository", "--max_iterations", "--drain_timeout", "--port", "--tls_cert",
        "--auth_token_file"}},
      {"glean-sim", {"generate", "replay", "render", "serve", "--version"}},
#ifdef GLEAN_BENCHMARKS
      {"glean-bench", {"--benchmark_filter"}},
      {"glean-load-bench", {"--clients", "--plans"}},
      {"glean-sim-step-bench", {"--episodes", "--data"}},
#endif
  };
  for (const auto& [binary, names] : flags) {
    const Finished run = RunCommand(binary, {"--help"});
    EXPECT_EQ(run.exit_code, 0) << binary << "\n" << run.output;
    EXPECT_FALSE(absl::StrContains(run.output, "No flags matched")) << binary;
    for (const std::string& name : names) {
      EXPECT_TRUE(absl::StrContains(run.output, name)) << binary << " --help lacks " << name << "\n"
                                                       << run.output;
    }
  }
}

TEST(HelpTest, VersionNamesTheVersionAndTheRevision) {
  std::vector<std::string> binaries = {"glean", "glean-server", "glean-sim"};
#ifdef GLEAN_BENCHMARKS
  binaries.insert(binaries.end(), {"glean-bench", "glean-load-bench", "glean-sim-step-bench"});
#endif
  for (const std::string& binary : binaries) {
    const Finished run = RunCommand(binary, {"--version"});
    EXPECT_EQ(run.exit_code, 0) << binary;
    EXPECT_EQ(run.output, binary + " " GLEAN_VERSION " (git " GLEAN_REVISION ")\n") << binary;
  }
}

TEST(HelpTest, ASubcommandListsItsOwnFlagsOnly) {
  const Finished plan = RunCommand("glean", {"plan", "--help"});
  EXPECT_EQ(plan.exit_code, 0);
  for (const char* name : {"--model", "--init", "--goal", "--iterations", "--rate", "--candidates",
                           "--hold_frames", "--server", "--model_version", "--deadline", "--tls_ca",
                           "--tls_cert", "--tls_key", "--tls_server_name", "--token_file"}) {
    EXPECT_TRUE(absl::StrContains(plan.output, name)) << name << "\n" << plan.output;
  }
  for (const char* name : {"--config", "--stop_after_epoch", "--planner", "--closed_loop"}) {
    EXPECT_FALSE(absl::StrContains(plan.output, name)) << name << "\n" << plan.output;
  }
  const Finished health = RunCommand("glean", {"health", "--help"});
  EXPECT_EQ(health.exit_code, 0);
  for (const char* name : {"ADDR", "--service", "--timeout", "--tls_ca", "--token_file"}) {
    EXPECT_TRUE(absl::StrContains(health.output, name)) << name << "\n" << health.output;
  }
  const Finished arm = RunCommand("glean", {"experiment", "arm", "--help"});
  EXPECT_EQ(arm.exit_code, 0);
  for (const char* name : {"--planner", "--sim", "--closed_loop", "--perturb", "--tls_ca"}) {
    EXPECT_TRUE(absl::StrContains(arm.output, name)) << name << "\n" << arm.output;
  }
  EXPECT_FALSE(absl::StrContains(arm.output, "--center"));
}

TEST(RefusalTest, AnotherSubcommandsFlagIsRefusedNamed) {
  const Finished run = RunCommand("glean", {"train", "--server", "x"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(absl::StrContains(run.output, "glean train: unknown flag --server")) << run.output;
}

TEST(RefusalTest, AnUnknownFlagIsRefusedNamed) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"generate", "--model", "m.pb", "--frobnicate"},
           {"generate", "--model", "m.pb", "--frobnicate=3"},
           {"plan", "--model", "m.pb", "--init", "a.csv", "--goal", "b.csv", "--version", "2"}}) {
    const Finished run = RunCommand("glean", args);
    EXPECT_EQ(run.exit_code, 2) << args[0];
    EXPECT_TRUE(absl::StrContains(run.output, "unknown flag --")) << run.output;
  }
  const Finished version = RunCommand(
      "glean", {"plan", "--model", "m.pb", "--init", "a.csv", "--goal", "b.csv", "--version", "2"});
  EXPECT_TRUE(absl::StrContains(version.output, "glean plan: unknown flag --version"))
      << "the served model's version is --model_version now\n"
      << version.output;
  const Finished command = RunCommand("glean", {"frobnicate"});
  EXPECT_EQ(command.exit_code, 2);
  EXPECT_TRUE(absl::StrContains(command.output, "'frobnicate'")) << command.output;
}

TEST(RefusalTest, GleanSimRefusesAnotherSubcommandsFlagSayingWhoseItIs) {
  const Finished render = RunCommand("glean-sim", {"render", "--episode_threads", "3"});
  EXPECT_EQ(render.exit_code, 2);
  EXPECT_TRUE(absl::StrContains(
      render.output, "glean-sim render: unknown flag --episode_threads (a flag of glean-sim serve"))
      << render.output;
  const Finished generate = RunCommand("glean-sim", {"generate", "--tls_cert=x.pem"});
  EXPECT_EQ(generate.exit_code, 2);
  EXPECT_TRUE(absl::StrContains(generate.output, "glean-sim generate: unknown flag --tls_cert"))
      << generate.output;
  // A flag the subcommand takes gets past the parse (to the subcommand's own complaint).
  const Finished own = RunCommand("glean-sim", {"render", "--frame_duration_s", "0.2"});
  EXPECT_TRUE(absl::StrContains(own.output, "--data and --out are required")) << own.output;
}

TEST(RefusalTest, BadValuesAreRefusedNamingTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"plan", "--model", "m.pb", "--init", "a.csv", "--goal", "b.csv", "--server", "h:1",
        "--deadline", "10 minutes"},
       "--deadline"},
      {{"plan", "--model", "m.pb", "--init", "a.csv", "--goal", "b.csv", "--seed", "-5"}, "--seed"},
      {{"plan", "--model", "m.pb", "--init", "a.csv", "--goal", "b.csv", "--iterations", "many"},
       "--iterations"},
      {{"health", "127.0.0.1:1", "--timeout=5"}, "--timeout"},
      {{"train", "--out", "dir"}, "--config"},
      {{"experiment", "arm", "--planner", "h:1", "--sim", "h:2", "--test", "t"}, "--out"},
  };
  for (const auto& [args, flag] : cases) {
    const Finished run = RunCommand("glean", args);
    EXPECT_EQ(run.exit_code, 2) << flag << "\n" << run.output;
    EXPECT_TRUE(absl::StrContains(run.output, flag)) << flag << "\n" << run.output;
  }
}

TEST(RefusalTest, BothFlagFormsAndDurationsParse) {
  // Bad files, good command lines: exit 1 (the model does not open), not 2.
  const Finished spaced = RunCommand(
      "glean", {"generate", "--model", "/nonexistent.pb", "--samples", "3", "--mode", "prior"});
  EXPECT_EQ(spaced.exit_code, 1) << spaced.output;
  const Finished joined = RunCommand(
      "glean", {"generate", "--model=/nonexistent.pb", "--samples=3", "--mode=prior", "--seed=4"});
  EXPECT_EQ(joined.exit_code, 1) << joined.output;
  const Finished duration =
      RunCommand("glean", {"plan", "--model=/nonexistent.pb", "--init", "a.csv", "--goal=b.csv",
                           "--deadline", "1m30s", "--hold_frames=0"});
  EXPECT_EQ(duration.exit_code, 1) << duration.output;
}

// The daemons: help per binary and subcommand without build paths, exit code 2 for a bad flag
// or value, said in one line that names it.
bool HasBuildPath(const std::string& output) {
  return absl::StrContains(output, ".cc") || absl::StrContains(output, "Flags from") ||
         absl::StrContains(output, GLEAN_SOURCE_DIR);
}

TEST(DaemonHelpTest, EachDaemonAndSubcommandListsItsOwnFlagsOnly) {
  const std::vector<std::string> security = {"--tls_cert",          "--tls_key",
                                             "--tls_client_ca",     "--auth_token_file",
                                             "--metrics_auth_file", "--insecure"};
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> has;
    std::vector<std::string> lacks;
    bool security;
  };
  const std::vector<Case> cases = {
      {{"glean-server", "--help"},
       {"--model_repository", "--planner_threads", "--drain_timeout", "--max_iterations", "--host",
        "--port", "--metrics_address", "--port_file", "--admin_token_file"},
       {"--episode_threads", "--real_time", "--frame_duration_s"},
       true},
      {{"glean-sim", "serve", "--help"},
       {"--episode_threads", "--queue_capacity", "--drain_timeout", "--max_episodes",
        "--episode_idle_timeout", "--real_time", "--frame_duration_s", "--contact_rule", "--host",
        "--port", "--metrics_address", "--port_file"},
       {"--train", "--seed", "--demo_move_cm", "--data", "--through_codec", "--index",
        "--admin_token_file", "--model_repository"},
       true},
      {{"glean-sim", "generate", "--help"},
       {"--train", "--test", "--seed", "--out", "--spread_disc_cm", "--open_at_disc",
        "--demo_move_frames", "--frame_duration_s", "--contact_rule"},
       {"--port", "--episode_threads", "--data", "--index", "--through_codec"},
       false},
      {{"glean-sim", "replay", "--help"},
       {"--data", "--through_codec", "--frame_duration_s", "--contact_rule"},
       {"--port", "--train", "--index", "--split"},
       false},
      {{"glean-sim", "render", "--help"},
       {"--data", "--split", "--index", "--out", "--frame_duration_s"},
       {"--port", "--train", "--through_codec"},
       false},
  };
  for (const Case& c : cases) {
    const std::vector<std::string> args(c.args.begin() + 1, c.args.end());
    const Finished run = RunCommand(c.args[0], args);
    const std::string line = absl::StrJoin(c.args, " ");
    EXPECT_EQ(run.exit_code, 0) << line << "\n" << run.output;
    EXPECT_FALSE(HasBuildPath(run.output)) << line << "\n" << run.output;
    for (const std::string& name : c.has) {
      EXPECT_TRUE(absl::StrContains(run.output, name)) << line << " lacks " << name;
    }
    for (const std::string& name : c.lacks) {
      EXPECT_FALSE(absl::StrContains(run.output, name)) << line << " lists " << name;
    }
    for (const std::string& name : security) {
      EXPECT_EQ(absl::StrContains(run.output, name), c.security) << line << ": " << name;
    }
  }
}

TEST(DaemonRefusalTest, AnUnknownFlagExits2InOneLineNamingIt) {
  const std::vector<std::vector<std::string>> lines = {
      {"glean-server", "--bogus"},        {"glean-server", "--bogus=3"},
      {"glean-sim", "serve", "--bogus"},  {"glean-sim", "generate", "--bogus"},
      {"glean-sim", "replay", "--bogus"}, {"glean-sim", "render", "--bogus"},
  };
  for (const std::vector<std::string>& line : lines) {
    const std::vector<std::string> args(line.begin() + 1, line.end());
    const Finished run = RunCommand(line[0], args);
    std::vector<std::string> command(line.begin(), line.end() - 1);
    const std::string name = absl::StrJoin(command, " ");
    EXPECT_EQ(run.exit_code, 2) << name << "\n" << run.output;
    EXPECT_TRUE(absl::StartsWith(run.output, name + ": unknown flag --bogus (")) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  }
}

TEST(DaemonRefusalTest, ABadValueExits2NamingTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      // Values the command line refuses.
      {{"glean-server", "--port", "abc"}, "--port"},
      {{"glean-server", "--drain_timeout", "10 minutes"}, "--drain_timeout"},
      {{"glean-sim", "serve", "--episode_idle_timeout=soon"}, "--episode_idle_timeout"},
      {{"glean-sim", "generate", "--seed", "-5"}, "--seed"},
      // Values the daemon refuses at start (INVALID_ARGUMENT), before it listens.
      {{"glean-server", "--threads_per_plan", "3"}, "threads_per_plan = 3"},
      {{"glean-sim", "serve", "--max_episodes", "0"}, "max_episodes = 0"},
      {{"glean-sim", "serve", "--contact_rule", "glue"}, "--contact_rule"},
  };
  for (const auto& [line, named] : cases) {
    const std::vector<std::string> args(line.begin() + 1, line.end());
    const Finished run = RunCommand(line[0], args);
    EXPECT_EQ(run.exit_code, 2) << named << "\n" << run.output;
    EXPECT_TRUE(absl::StrContains(run.output, named)) << named << "\n" << run.output;
  }
}

TEST(DaemonRefusalTest, AFlagGivenTwiceTakesItsLastValue) {
  // The first --threads_per_plan would be refused (exit 2); the last one is fine, and the missing
  // repository is what stops the daemon (exit 1).
  const Finished run = RunCommand("glean-server", {"--threads_per_plan=3", "--threads_per_plan=1",
                                                   "--model_repository=/nonexistent/repository",
                                                   "--port=0", "--metrics_address=127.0.0.1:0"});
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(absl::StrContains(run.output, "model_repository")) << run.output;
}

}  // namespace
}  // namespace glean
