// Client strings made fit for a status message or a log line: bounded and escaped, so a hostile
// name can neither forge a log line nor overflow a status's metadata.
#ifndef GLEAN_BASE_QUOTE_H_
#define GLEAN_BASE_QUOTE_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"

namespace glean {

// The first `max_chars` bytes of `text`, C-escaped (\n, \0, non-ASCII as \xNN) and in single
// quotes; a longer text ends with "...' (N bytes)".
std::string Quote(absl::string_view text, size_t max_chars = 64);

}  // namespace glean

#endif  // GLEAN_BASE_QUOTE_H_
