// Dims named on the command line: a comma-separated list of dim names or indices.
#ifndef GLEAN_CLI_DIM_LIST_H_
#define GLEAN_CLI_DIM_LIST_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace glean::cli {

// "block1_x,block1_y,13" against the model's dim names -> {11, 12, 13}. Errors name the flag
// and the entry; an empty text gives no dims.
absl::StatusOr<std::vector<int>> ParseDimList(absl::string_view text,
                                              const std::vector<std::string>& names,
                                              absl::string_view flag);

}  // namespace glean::cli

#endif  // GLEAN_CLI_DIM_LIST_H_
