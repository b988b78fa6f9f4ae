// Gives freed heap memory back to the system. A request refused as too large has passed through
// gRPC's buffers on its threads' malloc arenas; glibc keeps those pages after the free (a daemon
// that refused four 100 MiB requests stayed some 100 MiB above its start), so a thread trims the
// arenas once they hold more free memory than a threshold.
#ifndef GLEAN_SERVER_MEMORY_TRIMMER_H_
#define GLEAN_SERVER_MEMORY_TRIMMER_H_

#include <cstddef>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

namespace glean::server {

// Free heap bytes glibc holds (mallinfo2's fordblks) and, when they exceed `threshold_bytes`,
// malloc_trim(0). Returns whether it trimmed.
bool TrimFreeHeap(size_t threshold_bytes);

// Checks every `interval` on its own thread and trims past the threshold. Owned by the daemon;
// the destructor stops the thread. Thread-compatible (construct and destroy on one thread).
class MemoryTrimmer {
 public:
  MemoryTrimmer(absl::Duration interval, size_t threshold_bytes);
  ~MemoryTrimmer();
  MemoryTrimmer(const MemoryTrimmer&) = delete;
  MemoryTrimmer& operator=(const MemoryTrimmer&) = delete;

 private:
  absl::Notification stop_;
  std::thread thread_;
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_MEMORY_TRIMMER_H_
