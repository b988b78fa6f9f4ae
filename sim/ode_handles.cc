#include "sim/ode_handles.h"

#include <cstdarg>
#include <mutex>

namespace glean::sim {
namespace {

thread_local int64_t ode_messages = 0;

void CountMessage(int, const char*, va_list) { ++ode_messages; }

// Releases the calling thread's ODE data when the thread ends.
struct OdeThreadData {
  OdeThreadData() { dAllocateODEDataForThread(dAllocateMaskAll); }
  ~OdeThreadData() { dCleanupODEAllDataForThread(); }
};

}  // namespace

void EnsureOdeThread() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&CountMessage);
  });
  thread_local OdeThreadData data;
  (void)data;
}

int64_t OdeMessageCount() { return ode_messages; }

}  // namespace glean::sim
