#include "rpc/daemon_security.h"

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "base/log.h"

namespace glean::rpc {

bool IsLoopbackHost(absl::string_view host) {
  absl::ConsumePrefix(&host, "[");
  absl::ConsumeSuffix(&host, "]");
  return absl::StartsWith(host, "127.") || host == "::1" ||
         absl::EqualsIgnoreCase(host, "localhost");
}

absl::Status CheckExposure(absl::string_view host, absl::string_view metrics_address,
                           const DaemonSecurity& security) {
  std::vector<std::string> missing;
  if (!IsLoopbackHost(host)) {
    if (!security.tls.enabled()) {
      missing.push_back(absl::StrCat("--host ", host, " needs --tls_cert and --tls_key"));
    }
    if (security.tokens.token_file.empty() && security.tokens.admin_token_file.empty()) {
      missing.push_back(absl::StrCat("--host ", host, " needs --auth_token_file"));
    }
  }
  const size_t colon = metrics_address.rfind(':');
  const absl::string_view metrics_host =
      colon == absl::string_view::npos ? metrics_address : metrics_address.substr(0, colon);
  if (!IsLoopbackHost(metrics_host) && security.metrics_auth_file.empty()) {
    missing.push_back(
        absl::StrCat("--metrics_address ", metrics_address, " needs --metrics_auth_file"));
  }
  if (missing.empty()) return absl::OkStatus();
  const std::string what = absl::StrJoin(missing, "; ");
  if (security.insecure) {
    LogWarning(absl::StrCat("--insecure: serving beyond loopback unguarded: ", what));
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(
      absl::StrCat(what, " (a port beyond loopback must be guarded; --insecure serves it anyway)"));
}

}  // namespace glean::rpc
