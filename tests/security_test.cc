// glean-server and glean-sim guarded as an operator would guard them: TLS, mutual TLS and bearer
// tokens on the real daemons on loopback, the safe defaults, and what stays open.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/notification.h"
#include "base/atomic_file.h"
#include "client/control_session.h"
#include "client/episode_session.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "grpc/grpc.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/metric_value.h"
#include "tests/testing/temp_dir.h"

// What is left of that race: on a busy machine about 1 run in 12 of the TLS tests still ends with
// 904 bytes from libcrypto that nothing points to (a refused or finished TLS channel's, freed by
// gRPC 1.51 on its threads too late or not at all; the stack ends in CRYPTO_zalloc, libcrypto
// carries no frame to unwind further). Suppressed for this binary only, whose allocations from
// libcrypto are all gRPC's TLS: a leak anywhere else in glean still fails its test.
// NOLINTNEXTLINE(bugprone-reserved-identifier): the name is LeakSanitizer's hook.
extern "C" const char* __lsan_default_suppressions() { return "leak:CRYPTO_zalloc\n"; }

namespace glean {
namespace {

// gRPC frees a TLS channel's state on its own threads after the channel is gone; a test process
// that exits before they are done leaves it to LeakSanitizer as a leak (seen on a busy machine).
// A gRPC reference held for the whole run and released with grpc_shutdown_blocking makes the
// process wait for that cleanup.
class GrpcCleanupBeforeExit : public ::testing::Environment {
 public:
  void SetUp() override { grpc_init(); }
  void TearDown() override { grpc_shutdown_blocking(); }
};
::testing::Environment* const kGrpcCleanup =
    ::testing::AddGlobalTestEnvironment(new GrpcCleanupBeforeExit);

namespace v1 = glean::v1;
using ::glean::testing::DaemonProcess;
using ::glean::testing::MakeTempDir;
using Health = grpc::health::v1::HealthCheckResponse;
using std::chrono::milliseconds;

const std::string kServer = GLEAN_BIN_DIR "/glean-server";
const std::string kSim = GLEAN_BIN_DIR "/glean-sim";
const std::string kStrong = GLEAN_SOURCE_DIR "/model_repository/branching_strong/1/model.pb";
const std::string kMakeCerts = GLEAN_SOURCE_DIR "/scripts/make_test_certs.sh";

constexpr char kUserToken[] = "user-token-0123456789abcdef";
constexpr char kAdminToken[] = "admin-token-0123456789abcdef";

// Runs a shell command; its exit code and its stdout and stderr together.
int RunShell(const std::string& command, std::string* output) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof(buf), pipe)) > 0;) output->append(buf, n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Certificates, token files and a model repository in a fresh directory.
class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("security_test_");
    std::string out;
    ASSERT_EQ(RunShell(kMakeCerts + " " + dir_ + "/certs", &out), 0) << out;
    ASSERT_TRUE(MakeDirectories(dir_ + "/repo/branching/1").ok());
    absl::StatusOr<std::string> model = ReadFile(kStrong);
    ASSERT_TRUE(model.ok());
    ASSERT_TRUE(WriteFileAtomically(dir_ + "/repo/branching/1/model.pb", *model).ok());
    ASSERT_TRUE(
        WriteFileAtomically(dir_ + "/tokens", absl::StrCat("alice ", kUserToken, "\n")).ok());
    ASSERT_TRUE(
        WriteFileAtomically(dir_ + "/admin_tokens", absl::StrCat("root ", kAdminToken, "\n")).ok());
  }

  std::string Cert(const std::string& name) const { return dir_ + "/certs/" + name; }

  std::vector<std::string> TlsFlags() const {
    return {"--tls_cert=" + Cert("server.pem"), "--tls_key=" + Cert("server.key")};
  }
  std::vector<std::string> TokenFlags() const {
    return {"--auth_token_file=" + dir_ + "/tokens",
            "--admin_token_file=" + dir_ + "/admin_tokens"};
  }

  // glean-server with `flags`; its own directory for the log and port file.
  std::unique_ptr<DaemonProcess> StartServer(std::vector<std::string> flags,
                                             const std::string& name = "server") {
    flags.push_back("--model_repository=" + dir_ + "/repo");
    flags.push_back("--poll_interval=0");
    const std::string work = dir_ + "/" + name;
    EXPECT_TRUE(MakeDirectories(work).ok());
    return std::make_unique<DaemonProcess>(kServer, flags, work);
  }
  std::unique_ptr<DaemonProcess> StartSim(std::vector<std::string> flags,
                                          const std::string& name = "sim") {
    flags.insert(flags.begin(), "serve");
    const std::string work = dir_ + "/" + name;
    EXPECT_TRUE(MakeDirectories(work).ok());
    return std::make_unique<DaemonProcess>(kSim, flags, work);
  }

  client::ConnectionOptions Options(const std::string& ca, const std::string& token) const {
    client::ConnectionOptions o;
    o.tls.ca_file = ca.empty() ? "" : Cert(ca);
    o.token = token;
    o.max_attempts = 1;  // a refused handshake is final here
    o.deadline = absl::Seconds(30);
    return o;
  }

  std::unique_ptr<client::Planner> Planner(const DaemonProcess& d,
                                           const client::ConnectionOptions& o) {
    absl::StatusOr<std::unique_ptr<client::Planner>> p = client::Planner::Connect(d.address(), o);
    EXPECT_TRUE(p.ok()) << p.status();
    return p.ok() ? *std::move(p) : nullptr;
  }

  client::PlanRequest SmallPlan() const {
    client::PlanRequest r;
    r.model = "branching";
    r.initial = {0.5, 0.1};
    r.goal = {0.2, 0.9};
    r.options.iterations = 20;
    r.options.candidates = 4;
    r.options.seed = 1;
    return r;
  }

  // A raw channel with the test CA (and, with a client cert, mutual TLS).
  std::shared_ptr<grpc::Channel> TlsChannel(const DaemonProcess& d) const {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadFile(Cert("ca.pem")).value_or("");
    return grpc::CreateChannel(d.address(), grpc::SslCredentials(ssl));
  }

  std::string dir_;
};

int HealthOf(const std::shared_ptr<grpc::Channel>& channel, const std::string& service) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + milliseconds(10000));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  Health response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) return -static_cast<int>(status.error_code());
  return response.status();
}

grpc::StatusCode Reload(const std::shared_ptr<grpc::Channel>& channel, const std::string& token) {
  auto admin = v1::PlannerAdmin::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + milliseconds(10000));
  if (!token.empty()) context.AddMetadata("authorization", absl::StrCat("Bearer ", token));
  v1::ReloadModelsResponse response;
  return admin->ReloadModels(&context, v1::ReloadModelsRequest(), &response).error_code();
}

TEST_F(SecurityTest, TlsHandshakeSucceedsAndAPlanRuns) {
  std::unique_ptr<DaemonProcess> server = StartServer(TlsFlags());
  ASSERT_TRUE(server->ok()) << server->log();
  std::unique_ptr<client::Planner> planner = Planner(*server, Options("ca.pem", ""));
  absl::StatusOr<client::PlanResult> result = planner->Plan(SmallPlan());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->iterations, 20);
}

TEST_F(SecurityTest, TheServerNameOverrideMustMatchTheCertificate) {
  std::unique_ptr<DaemonProcess> server = StartServer(TlsFlags());
  ASSERT_TRUE(server->ok()) << server->log();
  client::ConnectionOptions o = Options("ca.pem", "");
  o.tls.server_name = "glean-server";  // one of the certificate's names, not the target's host
  EXPECT_TRUE(Planner(*server, o)->ListModels().ok());
  o.tls.server_name = "planner.example.com";
  EXPECT_EQ(Planner(*server, o)->ListModels().status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(SecurityTest, TheClientReadsTheFirstTokenLineAndNamesABadFile) {
  ASSERT_TRUE(
      WriteFileAtomically(dir_ + "/client_token", absl::StrCat("# mine\n\n  ", kUserToken, " \n"))
          .ok());
  absl::StatusOr<std::string> token = client::ReadTokenFile(dir_ + "/client_token");
  ASSERT_TRUE(token.ok()) << token.status();
  EXPECT_EQ(*token, kUserToken);
  absl::StatusOr<std::string> missing = client::ReadTokenFile(dir_ + "/no_such_file");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(absl::StrContains(missing.status().message(), dir_ + "/no_such_file"));
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/empty_token", "# none\n").ok());
  EXPECT_EQ(client::ReadTokenFile(dir_ + "/empty_token").status().code(),
            absl::StatusCode::kInvalidArgument);
  // A TLS file the client cannot read is named too.
  client::ConnectionOptions o = Options("", "");
  o.tls.ca_file = dir_ + "/no_such_ca.pem";
  absl::StatusOr<std::unique_ptr<client::Planner>> p = client::Planner::Connect("127.0.0.1:1", o);
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(absl::StrContains(p.status().message(), "tls.ca_file: cannot read '" + o.tls.ca_file))
      << p.status();
}

TEST_F(SecurityTest, OpensslSeesTheServerCertificate) {
  std::unique_ptr<DaemonProcess> server = StartServer(TlsFlags());
  ASSERT_TRUE(server->ok()) << server->log();
  std::string out;
  const int code =
      RunShell(absl::StrCat("openssl s_client -connect 127.0.0.1:", server->grpc_port(),
                            " -CAfile ", Cert("ca.pem"), " -alpn h2 </dev/null"),
               &out);
  EXPECT_EQ(code, 0) << out;
  EXPECT_TRUE(absl::StrContains(out, "subject=CN = glean-server")) << out;
  EXPECT_TRUE(absl::StrContains(out, "Verify return code: 0 (ok)")) << out;
}

TEST_F(SecurityTest, APlaintextClientOrOneTrustingAnotherCaIsRefused) {
  std::unique_ptr<DaemonProcess> server = StartServer(TlsFlags());
  ASSERT_TRUE(server->ok()) << server->log();
  for (const std::string ca : {"", "other_ca.pem"}) {
    std::unique_ptr<client::Planner> planner = Planner(*server, Options(ca, ""));
    EXPECT_EQ(planner->ListModels().status().code(), absl::StatusCode::kUnavailable) << ca;
  }
}

TEST_F(SecurityTest, MutualTlsNeedsTheClientCertificate) {
  std::vector<std::string> flags = TlsFlags();
  flags.push_back("--tls_client_ca=" + Cert("ca.pem"));
  std::unique_ptr<DaemonProcess> server = StartServer(flags);
  ASSERT_TRUE(server->ok()) << server->log();
  client::ConnectionOptions without = Options("ca.pem", "");
  EXPECT_EQ(Planner(*server, without)->ListModels().status().code(),
            absl::StatusCode::kUnavailable);
  client::ConnectionOptions with = without;
  with.tls.cert_file = Cert("client.pem");
  with.tls.key_file = Cert("client.key");
  absl::StatusOr<std::vector<client::ModelInfo>> models = Planner(*server, with)->ListModels();
  ASSERT_TRUE(models.ok()) << models.status();
  EXPECT_EQ(models->size(), 1u);
  // A client certificate the client CA did not sign is refused too.
  std::string out;
  ASSERT_EQ(RunShell(absl::StrCat("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 "
                                  "-nodes -subj /CN=stranger -days 1 -keyout ",
                                  dir_, "/stranger.key -out ", dir_, "/stranger.pem"),
                     &out),
            0)
      << out;
  with.tls.cert_file = dir_ + "/stranger.pem";
  with.tls.key_file = dir_ + "/stranger.key";
  EXPECT_EQ(Planner(*server, with)->ListModels().status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(SecurityTest, TokensGuardEveryCallAndTheAdminTokenTheAdminCalls) {
  std::vector<std::string> flags = TlsFlags();
  for (const std::string& f : TokenFlags()) flags.push_back(f);
  std::unique_ptr<DaemonProcess> server = StartServer(flags);
  ASSERT_TRUE(server->ok()) << server->log();

  for (const std::string token : {"", "user-token-0123456789abcdeX"}) {
    std::unique_ptr<client::Planner> planner = Planner(*server, Options("ca.pem", token));
    EXPECT_EQ(planner->ListModels().status().code(), absl::StatusCode::kUnauthenticated);
    EXPECT_EQ(planner->GetModel("branching").status().code(), absl::StatusCode::kUnauthenticated);
    EXPECT_EQ(planner->Plan(SmallPlan()).status().code(), absl::StatusCode::kUnauthenticated);
    EXPECT_EQ(planner->CancelPlan("x").code(), absl::StatusCode::kUnauthenticated);
    client::ControlSettings control;
    control.model = "branching";
    control.first_frame = {0.5, 0.1};
    control.goal = {0.2, 0.9};
    EXPECT_EQ(planner->StartControl(control).status().code(), absl::StatusCode::kUnauthenticated);
  }
  for (const std::string token : {kUserToken, kAdminToken}) {
    absl::StatusOr<client::PlanResult> result =
        Planner(*server, Options("ca.pem", token))->Plan(SmallPlan());
    EXPECT_TRUE(result.ok()) << result.status();
  }

  const std::shared_ptr<grpc::Channel> channel = TlsChannel(*server);
  EXPECT_EQ(Reload(channel, ""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Reload(channel, kUserToken), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(Reload(channel, kAdminToken), grpc::StatusCode::OK);
  EXPECT_FALSE(absl::StrContains(server->log(), kUserToken));
  EXPECT_FALSE(absl::StrContains(server->log(), kAdminToken));
}

// With tokens on, a caller is its token's name: the per-caller limit and plan ownership follow it.
TEST_F(SecurityTest, WithTokensPlansBelongToTheTokensName) {
  std::vector<std::string> flags = TlsFlags();
  for (const std::string& f : TokenFlags()) flags.push_back(f);
  flags.push_back("--planner_threads=2");
  flags.push_back("--max_plans_per_caller=1");
  std::unique_ptr<DaemonProcess> server = StartServer(flags);
  ASSERT_TRUE(server->ok()) << server->log();
  std::unique_ptr<client::Planner> alice = Planner(*server, Options("ca.pem", kUserToken));
  std::unique_ptr<client::Planner> root = Planner(*server, Options("ca.pem", kAdminToken));
  client::PlanRequest long_plan = SmallPlan();
  long_plan.options.iterations = 20000;
  long_plan.options.candidates = 60;
  absl::Notification accepted;
  std::string plan_id;
  absl::Status long_status;
  std::thread plan([&] {
    long_status = alice
                      ->Plan(long_plan, nullptr,
                             [&](const client::PlanAccepted& a) {
                               plan_id = a.plan_id;
                               accepted.Notify();
                             })
                      .status();
  });
  ASSERT_TRUE(accepted.WaitForNotificationWithTimeout(absl::Seconds(30)));
  EXPECT_EQ(alice->Plan(SmallPlan()).status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(root->Plan(SmallPlan()).ok());
  EXPECT_EQ(root->CancelPlan(plan_id).code(), absl::StatusCode::kPermissionDenied);
  EXPECT_TRUE(alice->CancelPlan(plan_id).ok());
  plan.join();
  EXPECT_EQ(long_status.code(), absl::StatusCode::kCancelled) << long_status;
}

// Reflection without a token is checked from Python (tests/python/security_api_test.py).
TEST_F(SecurityTest, HealthAnswersWithoutATokenAndDrainTurnsEveryNameNotServing) {
  std::vector<std::string> flags = TlsFlags();
  for (const std::string& f : TokenFlags()) flags.push_back(f);
  flags.push_back("--planner_threads=1");
  std::unique_ptr<DaemonProcess> server = StartServer(flags);
  ASSERT_TRUE(server->ok()) << server->log();
  const std::shared_ptr<grpc::Channel> channel = TlsChannel(*server);
  const std::vector<std::string> names = {"", "glean.v1.Planner", "glean.v1.PlannerAdmin"};
  for (const std::string& name : names) EXPECT_EQ(HealthOf(channel, name), Health::SERVING) << name;

  // A running plan holds the drain open while health is read.
  client::ConnectionOptions o = Options("ca.pem", kUserToken);
  std::unique_ptr<client::Planner> planner = Planner(*server, o);
  client::PlanRequest long_plan = SmallPlan();
  long_plan.options.iterations = 20000;
  long_plan.options.candidates = 60;
  absl::Notification accepted;
  std::thread plan([&] {
    planner->Plan(long_plan, nullptr, [&](const client::PlanAccepted&) { accepted.Notify(); })
        .status()
        .IgnoreError();
  });
  ASSERT_TRUE(accepted.WaitForNotificationWithTimeout(absl::Seconds(30)));
  server->Signal(SIGTERM);
  for (int i = 0; i < 400 && HealthOf(channel, "") == Health::SERVING; ++i) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  for (const std::string& name : names) {
    EXPECT_EQ(HealthOf(channel, name), Health::NOT_SERVING) << name;
  }
  server->Signal(SIGKILL);
  plan.join();
}

TEST_F(SecurityTest, ASecondDaemonOnATakenPortExitsSayingTheAddressIsInUse) {
  std::unique_ptr<DaemonProcess> server = StartServer({});
  ASSERT_TRUE(server->ok()) << server->log();
  std::unique_ptr<DaemonProcess> second =
      StartServer({absl::StrCat("--port=", server->grpc_port())}, "second_server");
  EXPECT_FALSE(second->ok());
  EXPECT_NE(second->Wait(milliseconds(30000)), 0);
  EXPECT_TRUE(absl::StrContains(second->log(), "the address is in use")) << second->log();

  std::unique_ptr<DaemonProcess> sim = StartSim({});
  ASSERT_TRUE(sim->ok()) << sim->log();
  std::unique_ptr<DaemonProcess> second_sim =
      StartSim({absl::StrCat("--port=", sim->grpc_port())}, "second_sim");
  EXPECT_FALSE(second_sim->ok());
  EXPECT_NE(second_sim->Wait(milliseconds(30000)), 0);
  EXPECT_TRUE(absl::StrContains(second_sim->log(), "the address is in use")) << second_sim->log();
}

TEST_F(SecurityTest, ANonLoopbackHostNeedsTlsAndTokensOrInsecure) {
  for (const std::string host : {"--host=0.0.0.0", "--host=::"}) {
    std::unique_ptr<DaemonProcess> refused = StartServer({host}, "refused");
    EXPECT_FALSE(refused->ok());
    EXPECT_NE(refused->Wait(milliseconds(30000)), 0);
    EXPECT_TRUE(absl::StrContains(refused->log(), "needs --tls_cert and --tls_key"))
        << refused->log();
    EXPECT_TRUE(absl::StrContains(refused->log(), "needs --auth_token_file")) << refused->log();
  }
  // TLS alone is not enough.
  std::unique_ptr<DaemonProcess> tls_only = StartServer(
      {"--host=0.0.0.0", "--tls_cert=" + Cert("server.pem"), "--tls_key=" + Cert("server.key")},
      "tls_only");
  EXPECT_FALSE(tls_only->ok());
  EXPECT_TRUE(absl::StrContains(tls_only->log(), "needs --auth_token_file")) << tls_only->log();
  EXPECT_FALSE(absl::StrContains(tls_only->log(), "needs --tls_cert")) << tls_only->log();
  // Metrics beyond loopback need a password.
  std::unique_ptr<DaemonProcess> metrics =
      StartServer({"--metrics_address=0.0.0.0:0"}, "open_metrics");
  EXPECT_FALSE(metrics->ok());
  EXPECT_TRUE(absl::StrContains(metrics->log(), "needs --metrics_auth_file")) << metrics->log();

  std::unique_ptr<DaemonProcess> insecure =
      StartServer({"--host=0.0.0.0", "--insecure"}, "insecure");
  ASSERT_TRUE(insecure->ok()) << insecure->log();
  EXPECT_TRUE(absl::StrContains(insecure->log(), "WARNING")) << insecure->log();
  EXPECT_TRUE(absl::StrContains(insecure->log(), "--insecure")) << insecure->log();
  EXPECT_TRUE(Planner(*insecure, Options("", ""))->ListModels().ok());

  std::vector<std::string> guarded = TlsFlags();
  for (const std::string& f : TokenFlags()) guarded.push_back(f);
  guarded.push_back("--host=0.0.0.0");
  std::unique_ptr<DaemonProcess> ok = StartServer(guarded, "guarded");
  ASSERT_TRUE(ok->ok()) << ok->log();
  EXPECT_FALSE(absl::StrContains(ok->log(), "WARNING")) << ok->log();

  std::unique_ptr<DaemonProcess> sim = StartSim({"--host=0.0.0.0"}, "refused_sim");
  EXPECT_FALSE(sim->ok());
  EXPECT_NE(sim->Wait(milliseconds(30000)), 0);
  EXPECT_TRUE(absl::StrContains(sim->log(), "needs --auth_token_file")) << sim->log();
}

TEST_F(SecurityTest, PlannerAdminWithoutTokensAnswersAnIpv6LoopbackCaller) {
  std::unique_ptr<DaemonProcess> server = StartServer({"--host=::1"});
  ASSERT_TRUE(server->ok()) << server->log();
  const std::shared_ptr<grpc::Channel> channel = grpc::CreateChannel(
      absl::StrCat("[::1]:", server->grpc_port()), grpc::InsecureChannelCredentials());
  EXPECT_EQ(Reload(channel, ""), grpc::StatusCode::OK);
}

TEST_F(SecurityTest, TheSimulatorNeedsATokenOverTls) {
  std::vector<std::string> flags = TlsFlags();
  flags.push_back("--auth_token_file=" + dir_ + "/tokens");
  std::unique_ptr<DaemonProcess> sim = StartSim(flags);
  ASSERT_TRUE(sim->ok()) << sim->log();
  const std::shared_ptr<grpc::Channel> channel = TlsChannel(*sim);
  EXPECT_EQ(HealthOf(channel, ""), Health::SERVING);
  EXPECT_EQ(HealthOf(channel, "glean.v1.Simulator"), Health::SERVING);

  for (const std::string token : {"", "user-token-0123456789abcdeX"}) {
    absl::StatusOr<std::unique_ptr<client::Simulator>> s =
        client::Simulator::Connect(sim->address(), Options("ca.pem", token));
    ASSERT_TRUE(s.ok());
    EXPECT_EQ((*s)->Describe().status().code(), absl::StatusCode::kUnauthenticated);
    client::SimScene scene;
    scene.blocks_cm = {{0, 20}, {10, 20}};
    scene.discs_cm = {{0, 30}, {10, 30}};
    EXPECT_EQ((*s)->StartEpisode(scene, client::EpisodeSettings()).status().code(),
              absl::StatusCode::kUnauthenticated);
  }
  absl::StatusOr<std::unique_ptr<client::Simulator>> plaintext =
      client::Simulator::Connect(sim->address(), Options("", kUserToken));
  ASSERT_TRUE(plaintext.ok());
  EXPECT_EQ((*plaintext)->Describe().status().code(), absl::StatusCode::kUnavailable);
  absl::StatusOr<std::unique_ptr<client::Simulator>> s =
      client::Simulator::Connect(sim->address(), Options("ca.pem", kUserToken));
  ASSERT_TRUE(s.ok());
  absl::StatusOr<client::SimulatorInfo> info = (*s)->Describe();
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->frames, 80);
}

// GET /metrics from 127.0.0.1:port with an optional Authorization header; the status line.
std::string MetricsStatusLine(int port, const std::string& authorization) {
  const std::string text = ::glean::testing::GetMetrics(port, authorization);
  return text.substr(0, text.find("\r\n"));
}

TEST_F(SecurityTest, MetricsWithAPasswordAskForBasicAuth) {
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/metrics_auth", "prometheus:scrape-secret-1\n").ok());
  std::unique_ptr<DaemonProcess> server =
      StartServer({"--metrics_auth_file=" + dir_ + "/metrics_auth"});
  ASSERT_TRUE(server->ok()) << server->log();
  EXPECT_TRUE(absl::StrContains(MetricsStatusLine(server->metrics_port(), ""), "401"));
  EXPECT_TRUE(
      absl::StrContains(MetricsStatusLine(server->metrics_port(),
                                          "Basic " + absl::Base64Escape("prometheus:wrong-secret")),
                        "401"));
  EXPECT_TRUE(absl::StrContains(
      MetricsStatusLine(server->metrics_port(),
                        "Basic " + absl::Base64Escape("prometheus:scrape-secret-1")),
      "200"));
}

}  // namespace
}  // namespace glean
