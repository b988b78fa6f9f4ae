// FUZZ_CHECK: a property a fuzz target asserts about what a parser accepted. A broken property
// aborts, so libFuzzer keeps the input as a crash, like a sanitizer report.
#ifndef GLEAN_FUZZ_FUZZ_CHECK_H_
#define GLEAN_FUZZ_FUZZ_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(condition, what)                                                       \
  do {                                                                                    \
    if (!(condition)) {                                                                   \
      std::fprintf(stderr, "%s:%d: property broken: %s (%s)\n", __FILE__, __LINE__, what, \
                   #condition);                                                           \
      std::abort();                                                                       \
    }                                                                                     \
  } while (false)

#endif  // GLEAN_FUZZ_FUZZ_CHECK_H_
