#include "cli/dim_list.h"

#include <algorithm>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace glean::cli {

absl::StatusOr<std::vector<int>> ParseDimList(absl::string_view text,
                                              const std::vector<std::string>& names,
                                              absl::string_view flag) {
  std::vector<int> dims;
  for (absl::string_view entry : absl::StrSplit(text, ',', absl::SkipWhitespace())) {
    entry = absl::StripAsciiWhitespace(entry);
    const auto named = std::find(names.begin(), names.end(), entry);
    int index = -1;
    if (named != names.end()) {
      index = static_cast<int>(named - names.begin());
    } else if (!absl::SimpleAtoi(entry, &index) || index < 0 ||
               index >= static_cast<int>(names.size())) {
      return absl::InvalidArgumentError(
          absl::StrCat("--", flag, ": '", entry, "' is neither a dim index 0..", names.size() - 1,
                       " nor a dim name (", absl::StrJoin(names, ", "), ")"));
    }
    dims.push_back(index);
  }
  return dims;
}

}  // namespace glean::cli
