// One number in a printf-style format chosen at run time, as a report's column formats are.
// absl::StrFormat checks its format at compile time and so takes only literals.
#ifndef GLEAN_BASE_FORMAT_NUMBER_H_
#define GLEAN_BASE_FORMAT_NUMBER_H_

#include <string>

#include "absl/strings/str_format.h"

namespace glean {

// `format` holds one conversion for a double ("%.4f", "%.2e"); anything else formats as "".
inline std::string FormatNumber(const char* format, double value) {
  std::string out;
  if (!absl::FormatUntyped(&out, absl::UntypedFormatSpec(format), {absl::FormatArg(value)})) {
    return "";
  }
  return out;
}

}  // namespace glean

#endif  // GLEAN_BASE_FORMAT_NUMBER_H_
