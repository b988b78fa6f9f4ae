// The glean CLI against real daemons on loopback: `glean health` on a serving glean-server and
// glean-sim, an unknown service and an address nothing listens on; and `glean plan` refusing a
// bad option with the same words whether the plan runs locally or on the server.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::DaemonProcess;
using ::glean::testing::Finished;
using ::glean::testing::MakeTempDir;

const std::string kIntermediate =
    GLEAN_SOURCE_DIR "/model_repository/branching_intermediate/1/model.pb";
const std::string kTest0 =
    GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_0_softmax10.csv";

// `glean args...`, its output in a log file of its own in `dir`.
Finished Glean(const std::string& dir, const std::vector<std::string>& args) {
  static int n = 0;
  return ::glean::testing::RunBinary("glean", args, dir + "/glean_" + std::to_string(n++) + ".log");
}

// The lines of `output` that start with "glean: ", the CLI's error lines.
std::vector<std::string> ErrorLines(const std::string& output) {
  std::vector<std::string> lines;
  for (absl::string_view line : absl::StrSplit(output, '\n')) {
    if (absl::StartsWith(line, "glean: ")) lines.emplace_back(line);
  }
  return lines;
}

// A model repository at `repo` serving the shipped branching_intermediate as version 1.
bool MakeRepository(const std::string& repo) {
  const std::string version = repo + "/branching_intermediate/1";
  absl::StatusOr<std::string> model = ReadFile(kIntermediate);
  return model.ok() && MakeDirectories(version).ok() &&
         WriteFileAtomically(version + "/model.pb", *model).ok();
}

// `glean plan` of test sequence 0 on the served branching_intermediate, written to `out`.
std::vector<std::string> ServedPlan(const std::string& address, const std::string& out) {
  return {"plan",   "--server", address, "--model", "branching_intermediate", "--init", kTest0,
          "--goal", kTest0,     "--out", out};
}

// A loopback port nothing listens on: bound, then closed, by this process.
int UnusedPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address = {};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof(address);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size) != 0) {
    ::close(fd);
    return 0;
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

class CliDaemonTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(MakeTempDir("cli_daemon_"));
    ASSERT_TRUE(MakeRepository(*dir_ + "/repo"));
    ASSERT_TRUE(MakeDirectories(*dir_ + "/server").ok());
    server_ = new DaemonProcess(GLEAN_BIN_DIR "/glean-server",
                                {"--model_repository=" + *dir_ + "/repo", "--poll_interval=0"},
                                *dir_ + "/server");
  }

  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
  }

  void SetUp() override { ASSERT_TRUE(server_->ok()) << server_->log(); }

  static std::string* dir_;
  static DaemonProcess* server_;
};

std::string* CliDaemonTest::dir_ = nullptr;
DaemonProcess* CliDaemonTest::server_ = nullptr;

TEST_F(CliDaemonTest, HealthOfAServingServer) {
  const Finished run = Glean(*dir_, {"health", server_->address()});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output, "SERVING\n");
  const Finished with_timeout = Glean(*dir_, {"health", server_->address(), "--timeout=2s"});
  EXPECT_EQ(with_timeout.exit_code, 0) << with_timeout.output;
  const Finished planner =
      Glean(*dir_, {"health", server_->address(), "--service", "glean.v1.Planner"});
  EXPECT_EQ(planner.exit_code, 0) << planner.output;
  EXPECT_EQ(planner.output, "SERVING\n");
}

TEST_F(CliDaemonTest, HealthOfAServingSim) {
  const std::string dir = MakeTempDir("cli_daemon_");
  DaemonProcess sim(GLEAN_BIN_DIR "/glean-sim", {"serve"}, dir);
  ASSERT_TRUE(sim.ok()) << sim.log();
  const Finished run = Glean(dir, {"health", sim.address(), "--timeout", "5s"});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output, "SERVING\n");
  const Finished simulator = Glean(dir, {"health", sim.address(), "--service=glean.v1.Simulator"});
  EXPECT_EQ(simulator.exit_code, 0) << simulator.output;
  EXPECT_EQ(simulator.output, "SERVING\n");
}

TEST_F(CliDaemonTest, HealthOfAnUnknownService) {
  const Finished run = Glean(*dir_, {"health", server_->address(), "--service", "no.such.Service"});
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(absl::StartsWith(run.output, "NOT_FOUND")) << run.output;
}

TEST_F(CliDaemonTest, HealthWhereNothingListens) {
  const int port = UnusedPort();
  ASSERT_NE(port, 0);
  const Finished run =
      Glean(*dir_, {"health", "127.0.0.1:" + std::to_string(port), "--timeout", "3s"});
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(absl::StartsWith(run.output, "UNAVAILABLE")) << run.output;
}

TEST_F(CliDaemonTest, HealthRefusesHalfAClientCertificate) {
  const Finished run = Glean(
      *dir_, {"health", server_->address(), "--tls_ca", "ca.pem", "--tls_cert", "client.pem"});
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(absl::StrContains(run.output, "--tls_key")) << run.output;
}

TEST_F(CliDaemonTest, LocalAndServedPlansRefuseBadOptionsInTheSameWords) {
  // Frames outside the codec range, and options outside the limits.
  const std::string outside_init = *dir_ + "/outside_init.csv";
  const std::string outside_goal = *dir_ + "/outside_goal.csv";
  ASSERT_TRUE(WriteFileAtomically(outside_init, "t,s0_d0,s0_d1\n0,1.5,0.2\n").ok());
  ASSERT_TRUE(WriteFileAtomically(outside_goal, "t,s0_d0,s0_d1\n0,0.5,0.5\n1,0.3,-0.5\n").ok());
  struct Case {
    std::string init, goal;
    std::vector<std::string> options;
    std::string message;
  };
  const std::vector<Case> cases = {
      {outside_init, kTest0, {}, "glean: initial[0] (x) = 1.5 is outside the codec range [0, 1]"},
      {kTest0, outside_goal, {}, "glean: goal[1] (y) = -0.5 is outside the codec range [0, 1]"},
      {kTest0, kTest0, {"--iterations", "-5"}, "glean: options.iterations = -5; need 1..20000"},
      {kTest0,
       kTest0,
       {"--iterations", "20001"},
       "glean: options.iterations = 20001; need 1..20000"},
      {kTest0, kTest0, {"--rate", "-0.5"}, "glean: options.rate = -0.5; need (0, 1]"},
      {kTest0, kTest0, {"--candidates", "-3"}, "glean: options.candidates = -3; need 1..1024"},
      {kTest0, kTest0, {"--hold_frames", "-2"}, "glean: options.hold_frames = -2; need 0..28"},
      {kTest0,
       kTest0,
       {"--hold_frames", "40", "--hold_dims", "x"},
       "glean: options.hold_frames = 40; need 0..28"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> local = {"plan", "--model", kIntermediate};
    std::vector<std::string> served = {
        "plan",  "--server",          server_->address(), "--model", "branching_intermediate",
        "--out", *dir_ + "/never.csv"};
    for (std::vector<std::string>* args : {&local, &served}) {
      args->insert(args->end(), {"--init", c.init, "--goal", c.goal});
      args->insert(args->end(), c.options.begin(), c.options.end());
    }
    const Finished local_run = Glean(*dir_, local);
    const Finished served_run = Glean(*dir_, served);
    EXPECT_EQ(local_run.exit_code, 1) << c.message << "\n" << local_run.output;
    EXPECT_EQ(served_run.exit_code, 1) << c.message << "\n" << served_run.output;
    const std::vector<std::string> local_errors = ErrorLines(local_run.output);
    ASSERT_EQ(local_errors.size(), 1u) << local_run.output;
    EXPECT_TRUE(absl::StartsWith(local_errors[0], c.message)) << local_errors[0];
    EXPECT_EQ(ErrorLines(served_run.output), local_errors) << served_run.output;
  }
  EXPECT_FALSE(ReadFile(*dir_ + "/never.csv").ok()) << "a refused plan writes nothing";
}

// A glean-server with TLS and a token file, and the certificates and token files its clients use.
class CliTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("cli_daemon_");
    const Finished certs = ::glean::testing::RunToEnd(
        {"/bin/bash", GLEAN_SOURCE_DIR "/scripts/make_test_certs.sh", dir_ + "/certs"},
        dir_ + "/certs.log");
    ASSERT_EQ(certs.exit_code, 0) << certs.output;
    ASSERT_TRUE(MakeRepository(dir_ + "/repo"));
    ASSERT_TRUE(WriteFileAtomically(dir_ + "/tokens", "alice cli-test-token-0123456789\n").ok());
    ASSERT_TRUE(WriteFileAtomically(dir_ + "/token", "# alice\ncli-test-token-0123456789\n").ok());
    ASSERT_TRUE(MakeDirectories(dir_ + "/server").ok());
    server_ = std::make_unique<DaemonProcess>(
        GLEAN_BIN_DIR "/glean-server",
        std::vector<std::string>{"--model_repository=" + dir_ + "/repo", "--poll_interval=0",
                                 "--tls_cert=" + dir_ + "/certs/server.pem",
                                 "--tls_key=" + dir_ + "/certs/server.key",
                                 "--auth_token_file=" + dir_ + "/tokens"},
        dir_ + "/server");
    ASSERT_TRUE(server_->ok()) << server_->log();
  }

  // `glean args...` with --tls_ca and --token_file appended.
  Finished Secure(std::vector<std::string> args) const {
    args.push_back("--tls_ca=" + dir_ + "/certs/ca.pem");
    args.push_back("--token_file");
    args.push_back(dir_ + "/token");
    return Glean(dir_, args);
  }

  std::string dir_;
  std::unique_ptr<DaemonProcess> server_;
};

TEST_F(CliTlsTest, HealthOverTls) {
  const Finished secure = Secure({"health", server_->address()});
  EXPECT_EQ(secure.exit_code, 0) << secure.output;
  EXPECT_EQ(secure.output, "SERVING\n");
  const Finished plaintext = Glean(dir_, {"health", server_->address(), "--timeout=3s"});
  EXPECT_EQ(plaintext.exit_code, 1) << "a plaintext check of a TLS port gets no answer";
  EXPECT_TRUE(absl::StartsWith(plaintext.output, "UNAVAILABLE")) << plaintext.output;
}

TEST_F(CliTlsTest, ServedPlanSendsTheToken) {
  std::vector<std::string> plan = ServedPlan(server_->address(), dir_ + "/plan.csv");
  plan.insert(plan.end(), {"--iterations", "-5"});
  // Past TLS and the token check, the server refuses the options: the token arrived.
  const Finished secure = Secure(plan);
  EXPECT_EQ(secure.exit_code, 1) << secure.output;
  EXPECT_EQ(ErrorLines(secure.output),
            std::vector<std::string>{"glean: options.iterations = -5; need 1..20000"})
      << secure.output;
  std::vector<std::string> without_token = plan;
  without_token.push_back("--tls_ca=" + dir_ + "/certs/ca.pem");
  const Finished refused = Glean(dir_, without_token);
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_FALSE(absl::StrContains(refused.output, "options.iterations")) << refused.output;
  std::vector<std::string> missing_file = without_token;
  missing_file.push_back("--token_file=" + dir_ + "/no_such_token");
  const Finished missing = Glean(dir_, missing_file);
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_TRUE(absl::StrContains(missing.output, "--token_file")) << missing.output;
}

TEST_F(CliTlsTest, ArmExperimentReachesBothDaemonsOverTls) {
  ASSERT_TRUE(MakeDirectories(dir_ + "/sim").ok());
  DaemonProcess sim(
      GLEAN_BIN_DIR "/glean-sim",
      {"serve", "--tls_cert=" + dir_ + "/certs/server.pem",
       "--tls_key=" + dir_ + "/certs/server.key", "--auth_token_file=" + dir_ + "/tokens"},
      dir_ + "/sim");
  ASSERT_TRUE(sim.ok()) << sim.log();
  const std::vector<std::string> arm = {
      "experiment", "arm",         "--planner", server_->address(),
      "--sim",      sim.address(), "--test",    GLEAN_SOURCE_DIR "/data/arm",
      "--out",      dir_ + "/arm"};
  // The sim described itself and the server listed its models, both over TLS with the token;
  // the server holds no arm model, so the experiment stops there.
  const Finished secure = Secure(arm);
  EXPECT_EQ(secure.exit_code, 1) << secure.output;
  EXPECT_TRUE(absl::StrContains(secure.output, "no 17-dim model is served by")) << secure.output;
  const Finished plaintext = Glean(dir_, arm);
  EXPECT_EQ(plaintext.exit_code, 1) << plaintext.output;
  EXPECT_FALSE(absl::StrContains(plaintext.output, "no 17-dim model")) << plaintext.output;
}

}  // namespace
}  // namespace glean
