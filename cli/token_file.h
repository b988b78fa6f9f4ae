// The bearer token of a token file, as client::ReadTokenFile states it (client/planner_client.h).
#ifndef GLEAN_CLI_TOKEN_FILE_H_
#define GLEAN_CLI_TOKEN_FILE_H_

#include <string>

#include "absl/status/statusor.h"

namespace glean::cli {

// The file's first line that is neither empty nor a '#' comment, trimmed. NOT_FOUND naming the
// path when unreadable; INVALID_ARGUMENT naming it when it holds no token.
absl::StatusOr<std::string> ReadToken(const std::string& path);

}  // namespace glean::cli

#endif  // GLEAN_CLI_TOKEN_FILE_H_
