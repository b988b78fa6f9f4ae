// The local backend of `glean sweep`: trials as child processes of `glean sweep-trial`, as many
// at a time as the machine has cores (or --jobs), each with the threads that leaves it.
#ifndef GLEAN_SWEEP_LOCAL_BACKEND_H_
#define GLEAN_SWEEP_LOCAL_BACKEND_H_

#include <atomic>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace glean::sweep {

struct LocalOptions {
  std::string glean;  // the glean binary
  int jobs = 0;       // trials at a time; 0: the cores
  int cores = 0;      // 0: the hardware threads
  // Set by a signal handler: the running trials get SIGTERM (each keeps its checkpoint), the
  // rest do not start, and the call ends CANCELLED.
  const std::atomic<bool>* stop_requested = nullptr;
};

// Runs `trials` of the sweep in `dir`, each logging to trials/<i>/log.txt, with a progress line.
// A trial that fails does not stop the others; the error then names each failed trial, its exit
// code and its log's last lines.
absl::Status RunTrialsLocally(const std::string& dir, const std::vector<int>& trials,
                              const LocalOptions& options);

// The threads each of `jobs` trials at a time gets on `cores` cores (at least 1).
int ThreadsPerTrial(int cores, int jobs);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_LOCAL_BACKEND_H_
