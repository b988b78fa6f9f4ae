// A request to end a long pass (a training epoch) early: one thread sets the flag (glean train's
// signal handler), the threads of the pass poll it between steps.
#ifndef GLEAN_MODELS_STOP_FLAG_H_
#define GLEAN_MODELS_STOP_FLAG_H_

#include <atomic>

namespace glean::models {

// Whether `stop` (nullptr: never) is set. Relaxed: a pass only needs to see it soon, and what it
// computed after that is discarded.
inline bool StopRequested(const std::atomic<bool>* stop) {
  return stop != nullptr && stop->load(std::memory_order_relaxed);
}

}  // namespace glean::models

#endif  // GLEAN_MODELS_STOP_FLAG_H_
