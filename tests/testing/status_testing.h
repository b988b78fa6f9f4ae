// Assertions on absl::Status for tests: the specific code and the words the message must hold.
#ifndef GLEAN_TESTS_TESTING_STATUS_TESTING_H_
#define GLEAN_TESTS_TESTING_STATUS_TESTING_H_

#include <initializer_list>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "gtest/gtest.h"

namespace glean::testing {

// Succeeds when `status` has `code` and its message contains every one of `parts`.
inline ::testing::AssertionResult HasError(const absl::Status& status, absl::StatusCode code,
                                           std::initializer_list<absl::string_view> parts) {
  if (status.code() != code) {
    return ::testing::AssertionFailure()
           << "code is " << absl::StatusCodeToString(status.code()) << ", want "
           << absl::StatusCodeToString(code) << " (status: " << status << ")";
  }
  for (absl::string_view part : parts) {
    if (status.message().find(part) == absl::string_view::npos) {
      return ::testing::AssertionFailure()
             << "message '" << status.message() << "' does not contain '" << part << "'";
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_STATUS_TESTING_H_
