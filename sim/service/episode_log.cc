#include "sim/service/episode_log.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/log.h"

namespace glean::sim {

void LogEpisode(absl::string_view kind, absl::string_view outcome, const absl::Status& status,
                double wall_s) {
  std::string line =
      absl::StrFormat("episode kind=%s outcome=%s wall_s=%.3f", kind, outcome, wall_s);
  if (!status.ok()) absl::StrAppend(&line, " error=\"", status.message(), "\"");
  LogInfo(line);
}

}  // namespace glean::sim
