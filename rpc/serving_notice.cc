#include "rpc/serving_notice.h"

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/log.h"

namespace glean::rpc {

absl::Status WritePortFile(const std::string& path, int grpc_port, int metrics_port) {
  return WriteFileAtomically(
      path, absl::StrCat("grpc_port=", grpc_port, "\nmetrics_port=", metrics_port, "\n"));
}

absl::Status AnnounceServing(const ServingNotice& notice) {
  const std::string metrics_host =
      notice.metrics_address.substr(0, notice.metrics_address.rfind(':'));
  LogInfo(absl::StrCat(notice.version, " serving ", notice.host, ":", notice.grpc_port,
                       ", metrics on http://", metrics_host, ":", notice.metrics_port, "/metrics"));
  if (notice.port_file.empty()) return absl::OkStatus();
  absl::Status written = WritePortFile(notice.port_file, notice.grpc_port, notice.metrics_port);
  if (written.ok()) return written;
  return absl::Status(written.code(), absl::StrCat("port_file: ", written.message()));
}

}  // namespace glean::rpc
