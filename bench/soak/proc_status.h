// A daemon's resident memory and thread count, read from /proc/<pid>/status, and the pid of a
// child this process started (the daemon the soak runs).
#ifndef GLEAN_BENCH_SOAK_PROC_STATUS_H_
#define GLEAN_BENCH_SOAK_PROC_STATUS_H_

#include <sys/types.h>

#include <string>

#include "absl/status/statusor.h"

namespace glean::soak {

struct ProcStatus {
  double rss_mb = 0;  // VmRSS
  int threads = 0;    // Threads
};

// NOT_FOUND naming the pid when the process is gone; DATA_LOSS when a field is missing.
absl::StatusOr<ProcStatus> ReadProcStatus(pid_t pid);

// The pid of this process's child whose command name (/proc/<pid>/comm, at most 15
// characters) starts `binary`'s base name; NOT_FOUND naming it when there is none.
absl::StatusOr<pid_t> FindChild(const std::string& binary);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_PROC_STATUS_H_
