#include "server/memory_trimmer.h"

#include <malloc.h>

namespace glean::server {

bool TrimFreeHeap(size_t threshold_bytes) {
  const struct mallinfo2 info = ::mallinfo2();
  if (info.fordblks <= threshold_bytes) return false;
  ::malloc_trim(0);
  return true;
}

MemoryTrimmer::MemoryTrimmer(absl::Duration interval, size_t threshold_bytes)
    : thread_([this, interval, threshold_bytes] {
        while (!stop_.WaitForNotificationWithTimeout(interval)) TrimFreeHeap(threshold_bytes);
      }) {}

MemoryTrimmer::~MemoryTrimmer() {
  stop_.Notify();
  thread_.join();
}

}  // namespace glean::server
