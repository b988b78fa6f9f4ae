#include "sim/ode_handles.h"

#include <mutex>

namespace glean::sim {
namespace {

// Releases the calling thread's ODE data when the thread ends.
struct OdeThreadData {
  OdeThreadData() { dAllocateODEDataForThread(dAllocateMaskAll); }
  ~OdeThreadData() { dCleanupODEAllDataForThread(); }
};

}  // namespace

void EnsureOdeThread() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local OdeThreadData data;
  (void)data;
}

}  // namespace glean::sim
