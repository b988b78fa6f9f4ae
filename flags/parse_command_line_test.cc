#include "flags/parse_command_line.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "flags/flag_types.h"
#include "gtest/gtest.h"

namespace glean::flags {
namespace {

// "demo serve --port N" and "demo render --out F", as a binary would declare them.
class ParseCommandLineTest : public ::testing::Test {
 protected:
  ParseCommandLineTest() : app_("demo: a test binary", "demo") {
    app_.set_version_flag("--version", "demo 1.0");
    app_.require_subcommand(1);
    serve_ = app_.add_subcommand("serve", "serves");
    serve_->add_option("--port", port_, "the port");
    AddDuration(serve_, "--drain_timeout", &drain_, "how long a drain may take");
    serve_->add_option("--seed", seed_, "a seed")->check(NotNegative());
    render_ = app_.add_subcommand("render", "draws");
    render_->add_option("--out", out_, "the file");
  }

  // Parses `args` after the program name; what it wrote on stderr goes to *err.
  std::optional<int> Parse(std::vector<std::string> args, std::string* err) {
    args.insert(args.begin(), "demo");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    ::testing::internal::CaptureStderr();
    ::testing::internal::CaptureStdout();
    const std::optional<int> exit_code =
        ParseCommandLine(app_, static_cast<int>(argv.size()), argv.data());
    *err = ::testing::internal::GetCapturedStderr();
    out_text_ = ::testing::internal::GetCapturedStdout();
    return exit_code;
  }

  CLI::App app_;
  CLI::App* serve_ = nullptr;
  CLI::App* render_ = nullptr;
  int port_ = 1;
  absl::Duration drain_ = absl::Seconds(30);
  uint64_t seed_ = 0;
  std::string out_;
  std::string out_text_;
};

TEST_F(ParseCommandLineTest, AGoodLineRunsOnWithItsValues) {
  std::string err;
  EXPECT_EQ(Parse({"serve", "--port", "7", "--drain_timeout=1m30s", "--seed", "4"}, &err),
            std::nullopt);
  EXPECT_EQ(port_, 7);
  EXPECT_EQ(drain_, absl::Seconds(90));
  EXPECT_EQ(seed_, 4u);
  EXPECT_TRUE(serve_->parsed());
  EXPECT_EQ(err, "");
}

TEST_F(ParseCommandLineTest, HelpAndVersionExit0) {
  std::string err;
  EXPECT_EQ(Parse({"serve", "--help"}, &err), 0);
  EXPECT_TRUE(absl::StrContains(out_text_, "--drain_timeout DURATION=30s")) << out_text_;
  EXPECT_FALSE(absl::StrContains(out_text_, "--out")) << out_text_;
  EXPECT_EQ(Parse({"--version"}, &err), 0);
  EXPECT_EQ(out_text_, "demo 1.0\n");
}

TEST_F(ParseCommandLineTest, AnUnknownFlagExits2NamingIt) {
  std::string err;
  EXPECT_EQ(Parse({"serve", "--bogus=3"}, &err), 2);
  EXPECT_EQ(err, "demo serve: unknown flag --bogus (`demo serve --help` lists its flags)\n");
}

TEST_F(ParseCommandLineTest, AnotherSubcommandsFlagSaysWhoseItIs) {
  std::string err;
  EXPECT_EQ(Parse({"render", "--port", "7"}, &err), 2);
  EXPECT_EQ(err,
            "demo render: unknown flag --port (a flag of demo serve; `demo render --help` lists "
            "its flags)\n");
}

TEST_F(ParseCommandLineTest, BadValuesExit2NamingTheFlag) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"serve", "--port", "seven"},
                                             {"serve", "--drain_timeout", "soon"},
                                             {"serve", "--seed", "-5"}}) {
    std::string err;
    EXPECT_EQ(Parse(args, &err), 2) << args[1];
    EXPECT_TRUE(absl::StartsWith(err, "demo serve: ")) << err;
    EXPECT_TRUE(absl::StrContains(err, args[1])) << err;
  }
}

TEST_F(ParseCommandLineTest, NoOrAnUnknownSubcommandExits2) {
  std::string err;
  EXPECT_EQ(Parse({}, &err), 2);
  EXPECT_TRUE(absl::StartsWith(err, "demo: ")) << err;
  EXPECT_EQ(Parse({"frobnicate"}, &err), 2);
  EXPECT_TRUE(absl::StrContains(err, "'frobnicate'")) << err;
}

TEST_F(ParseCommandLineTest, RunSubcommandRunsTheOneTheLineNames) {
  const std::vector<Subcommand> commands = {{serve_, [] { return 5; }},
                                            {render_, [] { return 7; }}};
  std::vector<std::string> args = {"demo", "render", "--out", "f.svg"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  EXPECT_EQ(RunSubcommand(app_, static_cast<int>(argv.size()), argv.data(), commands), 7);
  EXPECT_EQ(out_, "f.svg");
}

}  // namespace
}  // namespace glean::flags
