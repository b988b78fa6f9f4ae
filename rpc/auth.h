// Bearer-token authentication of gRPC calls for both daemons: token files read at start, one
// check per call, and who the caller is.
#ifndef GLEAN_RPC_AUTH_H_
#define GLEAN_RPC_AUTH_H_

#include <array>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "grpcpp/server_context.h"

namespace glean::rpc {

// What a call may do: kUser for the services' own calls, kAdmin for PlannerAdmin.
enum class Scope { kUser, kAdmin };

struct TokenAuthOptions {
  std::string token_file;        // user tokens (--auth_token_file)
  std::string admin_token_file;  // admin tokens (--admin_token_file)
};

// The tokens of a daemon. A call carries one in the metadata "authorization: Bearer <token>".
// Token files hold one token per line that is neither empty nor a '#' comment, either `TOKEN` or
// `NAME TOKEN`; an unnamed token is named after its line ("token-3"). Tokens are kept as SHA-256
// digests and compared in constant time; no token is ever printed.
//
// Admin calls: with tokens off they are allowed from loopback peers only; with tokens on they
// need an admin token, or, when no admin token file is given, a user token from a loopback peer.
//
// Loaded at start, immutable afterwards; thread-safe. Owned by a daemon, which hands a pointer
// to its services.
class TokenAuth {
 public:
  // Reads both files; both empty: authentication is off. INVALID_ARGUMENT naming the file and
  // line for a token shorter than 16 characters, a duplicate, or a file without a token;
  // NOT_FOUND naming the flag and path for an unreadable file.
  static absl::StatusOr<TokenAuth> Load(const TokenAuthOptions& options);

  bool enabled() const { return !user_.empty() || !admin_.empty(); }

  // OK; UNAUTHENTICATED without a token or with an unknown one; PERMISSION_DENIED for a user
  // token on an admin call. An admin token is also accepted on user calls.
  absl::Status Check(const grpc::ServerContextBase& context, Scope scope) const;

  // Who the call is, for plan ownership and per-caller limits: the token's name when tokens are
  // on, otherwise the peer's address without its port.
  std::string Caller(const grpc::ServerContextBase& context) const;

 private:
  using Digest = std::array<unsigned char, 32>;
  struct Token {
    std::string name;
    Digest digest;
  };

  // The token a call presents matched against every configured one; null when none matches.
  const Token* Find(const grpc::ServerContextBase& context, bool* admin) const;

  std::vector<Token> user_;
  std::vector<Token> admin_;
};

// True when `a` equals `b`. Both are hashed to SHA-256 first and the digests compared with
// CRYPTO_memcmp, so the time depends on neither the content nor where the two differ.
bool TokensEqual(absl::string_view a, absl::string_view b);

// True for a gRPC peer string of a loopback or Unix-socket caller: "ipv4:127.0.0.1:5000",
// "ipv6:[::1]:5000", "ipv6:%5B::1%5D:5000" (how gRPC writes it), "ipv6:[::ffff:127.0.0.1]:1",
// "unix:/path".
bool IsLoopbackPeer(absl::string_view peer);

// A peer string without its scheme and port, brackets decoded: "127.0.0.1", "::1", "unix:/p".
std::string PeerHost(absl::string_view peer);

// The token of an authorization metadata value "Bearer <token>"; empty for any other value.
absl::string_view BearerToken(absl::string_view authorization);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_AUTH_H_
