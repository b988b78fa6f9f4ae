// The channel every client opens: TLS from PEM files, gRPC's retry policy for the unary calls,
// round robin over a multi-address target; and the client's token file.
#include <algorithm>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/internal/grpc_call_util.h"

namespace glean::client {
namespace internal {
namespace {

absl::StatusOr<std::string> ReadWholeFile(const std::string& path, const char* field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat(field, ": cannot read '", path, "'"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The unary methods, which gRPC may retry: each either reads or is safe to repeat. The streamed
// Plan, Control, GenerateDemonstrations and RunEpisode are not listed; the client restarts a
// plan stream itself only when asked (retry_plan_streams).
constexpr const char* kUnaryMethods[][2] = {
    {"glean.v1.Planner", "ListModels"},       {"glean.v1.Planner", "GetModel"},
    {"glean.v1.Planner", "CancelPlan"},       {"glean.v1.PlannerAdmin", "LoadModel"},
    {"glean.v1.PlannerAdmin", "UnloadModel"}, {"glean.v1.PlannerAdmin", "ReloadModels"},
    {"glean.v1.Simulator", "Describe"},       {"glean.v1.Simulator", "ExecutePlan"},
};

std::string Seconds(absl::Duration d) {
  return absl::StrFormat("%.3fs", std::max(0.001, absl::ToDoubleSeconds(d)));
}

}  // namespace

std::string ServiceConfigJson(const ConnectionOptions& options) {
  std::string names;
  for (const auto& m : kUnaryMethods) {
    absl::StrAppend(&names, names.empty() ? "" : ",", "{\"service\":\"", m[0], "\",\"method\":\"",
                    m[1], "\"}");
  }
  std::string config = "{\"loadBalancingConfig\":[{\"round_robin\":{}}]";
  if (options.max_attempts >= 2) {
    // gRPC jitters each backoff and keeps every attempt within the call's deadline; it allows
    // at most 5 attempts.
    absl::StrAppend(&config, ",\"methodConfig\":[{\"name\":[", names,
                    "],\"retryPolicy\":{\"maxAttempts\":", std::min(options.max_attempts, 5),
                    ",\"initialBackoff\":\"", Seconds(options.initial_backoff),
                    "\",\"maxBackoff\":\"", Seconds(options.max_backoff),
                    "\",\"backoffMultiplier\":2,\"retryableStatusCodes\":[\"UNAVAILABLE\"]}}]");
  }
  absl::StrAppend(&config, "}");
  return config;
}

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeCredentials(const TlsOptions& tls) {
  if (tls.ca_file.empty()) {
    if (!tls.cert_file.empty() || !tls.key_file.empty()) {
      return absl::InvalidArgumentError(
          "tls.ca_file: empty, but a client certificate is set; mutual TLS needs the CA too");
    }
    return grpc::InsecureChannelCredentials();
  }
  if (tls.cert_file.empty() != tls.key_file.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("tls.cert_file '", tls.cert_file,
                                                   "' and tls.key_file '", tls.key_file,
                                                   "': give both or neither"));
  }
  grpc::SslCredentialsOptions ssl;
  absl::StatusOr<std::string> ca = ReadWholeFile(tls.ca_file, "tls.ca_file");
  if (!ca.ok()) return ca.status();
  ssl.pem_root_certs = *std::move(ca);
  if (!tls.cert_file.empty()) {
    absl::StatusOr<std::string> cert = ReadWholeFile(tls.cert_file, "tls.cert_file");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadWholeFile(tls.key_file, "tls.key_file");
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = *std::move(cert);
    ssl.pem_private_key = *std::move(key);
  }
  return grpc::SslCredentials(ssl);
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ConnectionOptions& options,
                                                           const char* field) {
  if (target.empty())
    return absl::InvalidArgumentError(absl::StrCat(field, ": the address is empty"));
  if (options.max_attempts < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts = ", options.max_attempts, "; need >= 1"));
  }
  if (options.initial_backoff <= absl::ZeroDuration() ||
      options.max_backoff < options.initial_backoff) {
    return absl::InvalidArgumentError(absl::StrCat(
        "initial_backoff = ", absl::FormatDuration(options.initial_backoff), ", max_backoff = ",
        absl::FormatDuration(options.max_backoff), "; need 0 < initial_backoff <= max_backoff"));
  }
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      MakeCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  args.SetServiceConfigJSON(ServiceConfigJson(options));
  // A server that starts late is reconnected to at the pace of the retries.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS,
              static_cast<int>(absl::ToInt64Milliseconds(options.initial_backoff)));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS,
              static_cast<int>(absl::ToInt64Milliseconds(options.max_backoff)));
  if (!options.tls.server_name.empty()) args.SetSslTargetNameOverride(options.tls.server_name);
  return grpc::CreateCustomChannel(target, *credentials, args);
}

}  // namespace internal

absl::StatusOr<std::string> ReadTokenFile(const std::string& path) {
  absl::StatusOr<std::string> text = internal::ReadWholeFile(path, "token file");
  if (!text.ok()) return text.status();
  for (absl::string_view line : absl::StrSplit(*text, '\n')) {
    line = absl::StripAsciiWhitespace(line);
    if (!line.empty() && line.front() != '#') return std::string(line);
  }
  return absl::InvalidArgumentError(absl::StrCat("token file '", path, "': no token in it"));
}

}  // namespace glean::client
