// One log line per ended episode of glean-sim, as glean-server logs one per plan.
#ifndef GLEAN_SIM_SERVICE_EPISODE_LOG_H_
#define GLEAN_SIM_SERVICE_EPISODE_LOG_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace glean::sim {

// `kind` is "execute" or "stepped"; `outcome` the metrics' label (success, failure, or a status
// code's). Status messages are the service's own,
// which quote what a client sent.
void LogEpisode(absl::string_view kind, absl::string_view outcome, const absl::Status& status,
                double wall_s);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_EPISODE_LOG_H_
