// Whether this build runs under a sanitizer. The sanitizer builds (clang -O1, every memory access
// or every synchronisation checked) run the numerics 10-30 times slower than a Release build, so
// a test that sizes its work to outlast a signal, or waits for work by the clock, sizes by this.
#ifndef GLEAN_TESTS_TESTING_SANITIZED_H_
#define GLEAN_TESTS_TESTING_SANITIZED_H_

#include "absl/base/config.h"

namespace glean::testing {

#if defined(ABSL_HAVE_ADDRESS_SANITIZER) || defined(ABSL_HAVE_THREAD_SANITIZER)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

// What a bounded wait for work multiplies its bound by.
inline constexpr int kWaitFactor = kSanitized ? 10 : 1;

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_SANITIZED_H_
