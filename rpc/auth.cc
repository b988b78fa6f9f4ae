#include "rpc/auth.h"

#include <openssl/crypto.h>
#include <openssl/sha.h>

#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/atomic_file.h"

namespace glean::rpc {
namespace {

constexpr size_t kMinTokenChars = 16;

struct ParsedToken {
  std::string name;
  std::string token;
  int line = 0;
};

// The tokens of one file's text; `flag` and `path` name it in errors, `prefix` names unnamed
// tokens ("token-3"). Errors name the line, never the token.
absl::StatusOr<std::vector<ParsedToken>> ParseTokens(absl::string_view text, absl::string_view flag,
                                                     absl::string_view path,
                                                     absl::string_view prefix) {
  std::vector<ParsedToken> tokens;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || line.front() == '#') continue;
    std::vector<absl::string_view> words =
        absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    const std::string where = absl::StrCat(flag, " ", path, " line ", line_number);
    if (words.size() > 2) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": need 'TOKEN' or 'NAME TOKEN', found ", words.size(), " words"));
    }
    ParsedToken t;
    t.line = line_number;
    t.name = words.size() == 2 ? std::string(words[0]) : absl::StrCat(prefix, "-", line_number);
    t.token = std::string(words.back());
    if (t.token.size() < kMinTokenChars) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": the token has ", t.token.size(),
                                                     " characters; need >= ", kMinTokenChars));
    }
    tokens.push_back(std::move(t));
  }
  if (tokens.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " ", path, ": no token in the file"));
  }
  return tokens;
}

absl::StatusOr<std::vector<ParsedToken>> ReadTokens(const std::string& path, absl::string_view flag,
                                                    absl::string_view prefix) {
  if (path.empty()) return std::vector<ParsedToken>{};
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) {
    return absl::Status(text.status().code(),
                        absl::StrCat(flag, ": cannot read ", path, ": ", text.status().message()));
  }
  return ParseTokens(*text, flag, path, prefix);
}

std::array<unsigned char, 32> Sha256(absl::string_view text) {
  std::array<unsigned char, 32> digest;
  SHA256(reinterpret_cast<const unsigned char*>(text.data()), text.size(), digest.data());
  return digest;
}

}  // namespace

bool TokensEqual(absl::string_view a, absl::string_view b) {
  const std::array<unsigned char, 32> da = Sha256(a);
  const std::array<unsigned char, 32> db = Sha256(b);
  return CRYPTO_memcmp(da.data(), db.data(), da.size()) == 0;
}

absl::string_view BearerToken(absl::string_view authorization) {
  absl::string_view value = absl::StripAsciiWhitespace(authorization);
  // RFC 6750: the scheme is case-insensitive.
  if (value.size() < 7 || !absl::EqualsIgnoreCase(value.substr(0, 7), "bearer ")) return {};
  return absl::StripAsciiWhitespace(value.substr(7));
}

bool IsLoopbackPeer(absl::string_view peer) {
  if (absl::StartsWith(peer, "unix:")) return true;
  const std::string host = PeerHost(peer);
  return absl::StartsWith(peer, "ipv4:127.") || host == "::1" ||
         absl::StartsWith(host, "::ffff:127.");
}

std::string PeerHost(absl::string_view peer) {
  if (absl::StartsWith(peer, "unix:")) return std::string(peer);
  absl::string_view rest = peer;
  if (!absl::ConsumePrefix(&rest, "ipv4:") && !absl::ConsumePrefix(&rest, "ipv6:")) {
    return std::string(peer);
  }
  const std::string decoded = absl::StrReplaceAll(rest, {{"%5B", "["}, {"%5D", "]"}});
  absl::string_view host = decoded;
  if (absl::ConsumePrefix(&host, "[")) {
    const size_t close = host.find(']');
    return std::string(host.substr(0, close));
  }
  const size_t colon = host.rfind(':');
  return std::string(colon == absl::string_view::npos ? host : host.substr(0, colon));
}

absl::StatusOr<TokenAuth> TokenAuth::Load(const TokenAuthOptions& options) {
  absl::StatusOr<std::vector<ParsedToken>> user =
      ReadTokens(options.token_file, "--auth_token_file", "token");
  if (!user.ok()) return user.status();
  absl::StatusOr<std::vector<ParsedToken>> admin =
      ReadTokens(options.admin_token_file, "--admin_token_file", "admin");
  if (!admin.ok()) return admin.status();

  TokenAuth auth;
  std::vector<std::pair<const ParsedToken*, std::string>> seen;  // token, "file line N"
  for (auto [tokens, list, flag, path] :
       {std::make_tuple(&*user, &auth.user_, "--auth_token_file", &options.token_file),
        std::make_tuple(&*admin, &auth.admin_, "--admin_token_file", &options.admin_token_file)}) {
    for (const ParsedToken& t : *tokens) {
      const std::string where = absl::StrCat(flag, " ", *path, " line ", t.line);
      for (const auto& [other, other_where] : seen) {
        if (other->token == t.token) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": the same token as ", other_where));
        }
        if (other->name == t.name) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": the name '", t.name, "' is taken by ", other_where));
        }
      }
      seen.emplace_back(&t, where);
      list->push_back({t.name, Sha256(t.token)});
    }
  }
  return auth;
}

const TokenAuth::Token* TokenAuth::Find(const grpc::ServerContextBase& context, bool* admin) const {
  const auto& metadata = context.client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) return nullptr;
  const absl::string_view token =
      BearerToken(absl::string_view(it->second.data(), it->second.size()));
  if (token.empty()) return nullptr;
  const Digest digest = Sha256(token);
  // Every configured token is compared, whichever matches, so the time says nothing of which.
  const Token* found = nullptr;
  for (const std::vector<Token>* list : {&admin_, &user_}) {
    for (const Token& t : *list) {
      if (CRYPTO_memcmp(t.digest.data(), digest.data(), digest.size()) == 0 && found == nullptr) {
        found = &t;
        *admin = list == &admin_;
      }
    }
  }
  return found;
}

absl::Status TokenAuth::Check(const grpc::ServerContextBase& context, Scope scope) const {
  const bool loopback = IsLoopbackPeer(context.peer());
  if (!enabled()) {
    if (scope == Scope::kUser || loopback) return absl::OkStatus();
    return absl::PermissionDeniedError(
        absl::StrCat("admin calls are allowed from loopback only; the caller is ", context.peer()));
  }
  bool admin = false;
  const Token* token = Find(context, &admin);
  if (token == nullptr) {
    const bool has_header = context.client_metadata().count("authorization") > 0;
    return absl::UnauthenticatedError(
        has_header ? "authorization: unknown token"
                   : "authorization: missing; send 'authorization: Bearer <token>'");
  }
  if (scope == Scope::kUser || admin) return absl::OkStatus();
  if (admin_.empty() && loopback) return absl::OkStatus();
  return absl::PermissionDeniedError(absl::StrCat(
      "admin calls need an admin token (--admin_token_file); '", token->name, "' is a user token"));
}

std::string TokenAuth::Caller(const grpc::ServerContextBase& context) const {
  if (enabled()) {
    bool admin = false;
    if (const Token* token = Find(context, &admin)) return token->name;
  }
  return PeerHost(context.peer());
}

}  // namespace glean::rpc
