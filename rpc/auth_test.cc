#include "rpc/auth.h"

#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "grpcpp/client_context.h"
#include "gtest/gtest.h"
#include "rpc/grpc_server.h"
#include "rpc/rpc_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean::rpc {
namespace {

using testing::LoopbackChannel;

constexpr char kAlice[] = "alice-token-0123456789";
constexpr char kBob[] = "bob-token-0123456789ab";
constexpr char kRoot[] = "root-token-0123456789ab";

// `name` in this test process's own directory.
std::string TempPath(const std::string& name) {
  static const std::string dir = ::glean::testing::MakeTempDir("auth_test_");
  return absl::StrCat(dir, "/", name);
}

std::string WriteTokens(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  EXPECT_TRUE(WriteFileAtomically(path, text).ok());
  return path;
}

void ExpectError(const TokenAuthOptions& options, absl::StatusCode code,
                 const std::string& fragment) {
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load(options);
  ASSERT_FALSE(auth.ok());
  EXPECT_EQ(auth.status().code(), code);
  EXPECT_NE(auth.status().message().find(fragment), absl::string_view::npos) << auth.status();
}

TEST(TokenAuthLoadTest, BothFilesEmptyTurnsAuthenticationOff) {
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load({});
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_FALSE(auth->enabled());
}

TEST(TokenAuthLoadTest, ReadsNamedAndUnnamedTokensSkippingCommentsAndBlankLines) {
  const std::string path =
      WriteTokens("good", absl::StrCat("# users\n\nalice ", kAlice, "\n  ", kBob, "  \n# end\n"));
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load({path, ""});
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_TRUE(auth->enabled());
}

TEST(TokenAuthLoadTest, AShortTokenIsRefusedNamingFileAndLineButNotTheToken) {
  const std::string path = WriteTokens("short", absl::StrCat(kAlice, "\nshort-secret\n"));
  ExpectError({path, ""}, absl::StatusCode::kInvalidArgument,
              absl::StrCat("--auth_token_file ", path, " line 2: the token has 12 characters"));
  EXPECT_EQ(TokenAuth::Load({path, ""}).status().message().find("short-secret"),
            absl::string_view::npos);
}

TEST(TokenAuthLoadTest, ADuplicateTokenIsRefusedEvenAcrossTheTwoFiles) {
  const std::string users = WriteTokens("dup_users", absl::StrCat(kAlice, "\n", kAlice, "\n"));
  ExpectError(
      {users, ""}, absl::StatusCode::kInvalidArgument,
      absl::StrCat(users, " line 2: the same token as --auth_token_file ", users, " line 1"));
  const std::string one = WriteTokens("dup_one", absl::StrCat(kAlice, "\n"));
  const std::string admins = WriteTokens("dup_admins", absl::StrCat("root ", kAlice, "\n"));
  ExpectError({one, admins}, absl::StatusCode::kInvalidArgument,
              absl::StrCat("--admin_token_file ", admins, " line 1: the same token as"));
}

TEST(TokenAuthLoadTest, ADuplicateNameIsRefused) {
  const std::string path =
      WriteTokens("dup_name", absl::StrCat("alice ", kAlice, "\nalice ", kBob, "\n"));
  ExpectError({path, ""}, absl::StatusCode::kInvalidArgument,
              absl::StrCat(path, " line 2: the name 'alice' is taken"));
}

TEST(TokenAuthLoadTest, AFileWithoutTokensOrALineWithThreeWordsIsRefused) {
  const std::string empty = WriteTokens("empty", "# nothing yet\n\n");
  ExpectError({empty, ""}, absl::StatusCode::kInvalidArgument,
              absl::StrCat("--auth_token_file ", empty, ": no token in the file"));
  const std::string three = WriteTokens("three", absl::StrCat("a b ", kAlice, "\n"));
  ExpectError({three, ""}, absl::StatusCode::kInvalidArgument,
              absl::StrCat(three, " line 1: need 'TOKEN' or 'NAME TOKEN', found 3 words"));
}

TEST(TokenAuthLoadTest, AMissingFileNamesTheFlagAndThePath) {
  const std::string path = TempPath("does_not_exist");
  ExpectError({"", path}, absl::StatusCode::kNotFound,
              absl::StrCat("--admin_token_file: cannot read ", path));
}

TEST(TokensEqualTest, EqualOnlyForTheSameBytes) {
  EXPECT_TRUE(TokensEqual(kAlice, kAlice));
  EXPECT_FALSE(TokensEqual(kAlice, kBob));
  // A prefix, a longer text and a one-byte difference at either end are all different.
  const std::string alice = kAlice;
  EXPECT_FALSE(TokensEqual(alice, alice.substr(0, alice.size() - 1)));
  EXPECT_FALSE(TokensEqual(alice, alice + "x"));
  std::string first = alice, last = alice;
  first.front() ^= 1;
  last.back() ^= 1;
  EXPECT_FALSE(TokensEqual(alice, first));
  EXPECT_FALSE(TokensEqual(alice, last));
  EXPECT_TRUE(TokensEqual("", ""));
  EXPECT_FALSE(TokensEqual("", alice));
  // Embedded NULs count.
  EXPECT_FALSE(TokensEqual(std::string("a\0b", 3), std::string("a\0c", 3)));
}

TEST(BearerTokenTest, OnlyTheBearerSchemeCarriesAToken) {
  EXPECT_EQ(BearerToken("Bearer abc"), "abc");
  EXPECT_EQ(BearerToken("bearer  abc "), "abc");
  EXPECT_EQ(BearerToken("Basic abc"), "");
  EXPECT_EQ(BearerToken("abc"), "");
  EXPECT_EQ(BearerToken("Bearer "), "");
}

TEST(PeerTest, LoopbackPeersInEveryFormGrpcWrites) {
  EXPECT_TRUE(IsLoopbackPeer("ipv4:127.0.0.1:5000"));
  EXPECT_TRUE(IsLoopbackPeer("ipv4:127.3.2.1:5000"));
  EXPECT_TRUE(IsLoopbackPeer("ipv6:[::1]:5000"));
  EXPECT_TRUE(IsLoopbackPeer("ipv6:%5B::1%5D:5000"));
  EXPECT_TRUE(IsLoopbackPeer("ipv6:%5B::ffff:127.0.0.1%5D:5000"));
  EXPECT_TRUE(IsLoopbackPeer("unix:/tmp/glean.sock"));
  EXPECT_FALSE(IsLoopbackPeer("ipv4:10.0.0.1:5000"));
  EXPECT_FALSE(IsLoopbackPeer("ipv6:%5B::2%5D:5000"));
  EXPECT_FALSE(IsLoopbackPeer("ipv6:%5B::1:2%5D:5000"));
  EXPECT_FALSE(IsLoopbackPeer("ipv4:128.0.0.1:5000"));
}

TEST(PeerTest, PeerHostDropsSchemeAndPort) {
  EXPECT_EQ(PeerHost("ipv4:10.1.2.3:5000"), "10.1.2.3");
  EXPECT_EQ(PeerHost("ipv6:%5B2001:db8::1%5D:5000"), "2001:db8::1");
  EXPECT_EQ(PeerHost("ipv6:[::1]:5000"), "::1");
  EXPECT_EQ(PeerHost("unix:/tmp/s"), "unix:/tmp/s");
}

// A Simulator whose Describe answers auth.Check(scope) and names the caller in the trailing
// metadata "caller". Thread-safe (immutable).
class CheckingSimulator final : public glean::v1::Simulator::CallbackService {
 public:
  CheckingSimulator(const TokenAuth* auth, Scope scope) : auth_(auth), scope_(scope) {}
  grpc::ServerUnaryReactor* Describe(grpc::CallbackServerContext* context,
                                     const glean::v1::DescribeRequest*,
                                     glean::v1::SimulatorDescription*) override {
    context->AddTrailingMetadata("caller", auth_->Caller(*context));
    return FinishUnary(context, auth_->Check(*context, scope_));
  }

 private:
  const TokenAuth* const auth_;
  const Scope scope_;
};

struct CallResult {
  grpc::StatusCode code;
  std::string message;
  std::string caller;
};

CallResult Call(int port, const std::string& authorization) {
  auto stub = glean::v1::Simulator::NewStub(LoopbackChannel(port));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  if (!authorization.empty()) context.AddMetadata("authorization", authorization);
  glean::v1::SimulatorDescription description;
  const grpc::Status status = stub->Describe(&context, glean::v1::DescribeRequest(), &description);
  auto caller = context.GetServerTrailingMetadata().find("caller");
  return {status.error_code(), status.error_message(),
          caller == context.GetServerTrailingMetadata().end()
              ? ""
              : std::string(caller->second.data(), caller->second.size())};
}

class TokenAuthCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    users_ = WriteTokens("check_users", absl::StrCat("alice ", kAlice, "\n", kBob, "\n"));
    admins_ = WriteTokens("check_admins", absl::StrCat("root ", kRoot, "\n"));
  }
  std::string users_, admins_;
};

TEST_F(TokenAuthCheckTest, UserCallsNeedAKnownTokenAndAdminTokensWorkToo) {
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load({users_, admins_});
  ASSERT_TRUE(auth.ok()) << auth.status();
  CheckingSimulator service(&*auth, Scope::kUser);
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->port();

  CallResult none = Call(port, "");
  EXPECT_EQ(none.code, grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(none.message.find("authorization: missing"), std::string::npos) << none.message;
  CallResult wrong = Call(port, absl::StrCat("Bearer ", kAlice, "x"));
  EXPECT_EQ(wrong.code, grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(wrong.message, "authorization: unknown token");
  EXPECT_EQ(Call(port, absl::StrCat("Basic ", kAlice)).code, grpc::StatusCode::UNAUTHENTICATED);

  CallResult alice = Call(port, absl::StrCat("Bearer ", kAlice));
  EXPECT_EQ(alice.code, grpc::StatusCode::OK) << alice.message;
  EXPECT_EQ(alice.caller, "alice");
  CallResult bob = Call(port, absl::StrCat("Bearer ", kBob));
  EXPECT_EQ(bob.code, grpc::StatusCode::OK) << bob.message;
  EXPECT_EQ(bob.caller, "token-2");  // unnamed: after its line
  CallResult root = Call(port, absl::StrCat("Bearer ", kRoot));
  EXPECT_EQ(root.code, grpc::StatusCode::OK) << root.message;
  EXPECT_EQ(root.caller, "root");
}

TEST_F(TokenAuthCheckTest, AdminCallsNeedAnAdminToken) {
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load({users_, admins_});
  ASSERT_TRUE(auth.ok()) << auth.status();
  CheckingSimulator service(&*auth, Scope::kAdmin);
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->port();
  CallResult alice = Call(port, absl::StrCat("Bearer ", kAlice));
  EXPECT_EQ(alice.code, grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(alice.message.find("'alice' is a user token"), std::string::npos) << alice.message;
  EXPECT_EQ(Call(port, "").code, grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Call(port, absl::StrCat("Bearer ", kRoot)).code, grpc::StatusCode::OK);
}

TEST_F(TokenAuthCheckTest, WithoutAdminTokensAUserTokenFromLoopbackMayAdminister) {
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load({users_, ""});
  ASSERT_TRUE(auth.ok()) << auth.status();
  CheckingSimulator service(&*auth, Scope::kAdmin);
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_EQ(Call((*server)->port(), absl::StrCat("Bearer ", kAlice)).code, grpc::StatusCode::OK);
  EXPECT_EQ(Call((*server)->port(), "").code, grpc::StatusCode::UNAUTHENTICATED);
}

TEST(TokenAuthOffTest, EveryCallPassesAndTheCallerIsThePeerAddress) {
  absl::StatusOr<TokenAuth> auth = TokenAuth::Load({});
  ASSERT_TRUE(auth.ok());
  CheckingSimulator service(&*auth, Scope::kAdmin);  // loopback: admin calls pass
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  CallResult result = Call((*server)->port(), "");
  EXPECT_EQ(result.code, grpc::StatusCode::OK) << result.message;
  EXPECT_EQ(result.caller, "127.0.0.1");
}

}  // namespace
}  // namespace glean::rpc
