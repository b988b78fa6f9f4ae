#include "experiments/arm_cases.h"

#include <cmath>
#include <map>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "models/csv.h"
#include "sim/arm_frame.h"

namespace glean::experiments {

using sim::kFrameDims;

absl::StatusOr<std::vector<ArmTestCase>> LoadArmCases(const std::string& csv_path,
                                                      const std::string& scenes_path) {
  absl::StatusOr<std::vector<models::Trajectory>> sequences = models::ReadSequencesCsv(csv_path);
  if (!sequences.ok()) return sequences.status();
  GLEAN_ASSIGN_OR_RETURN(std::string scenes_text, ReadFile(scenes_path));
  std::vector<absl::string_view> lines = absl::StrSplit(scenes_text, '\n', absl::SkipWhitespace());
  if (lines.size() != sequences->size() + 1) {
    return absl::InvalidArgumentError(absl::StrCat(scenes_path, ": ", lines.size() - 1,
                                                   " scenes for ", sequences->size(),
                                                   " sequences in ", csv_path));
  }
  std::vector<absl::string_view> header = absl::StrSplit(lines[0], ',');
  std::map<std::string, int> column;
  for (size_t i = 0; i < header.size(); ++i) column[std::string(header[i])] = i;
  for (const char* name : {"task_block", "task_disc", "block0_x_cm", "block0_y_cm", "block1_x_cm",
                           "block1_y_cm", "disc0_x_cm", "disc0_y_cm", "disc1_x_cm", "disc1_y_cm"}) {
    if (column.count(name) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(scenes_path, ": the header has no column '", name, "'"));
    }
  }
  std::vector<ArmTestCase> tests;
  for (size_t i = 0; i < sequences->size(); ++i) {
    if ((*sequences)[i].cols() != kFrameDims) {
      return absl::InvalidArgumentError(absl::StrCat(csv_path, ": sequence ", i, " has ",
                                                     (*sequences)[i].cols(), " dims, need 17"));
    }
    std::vector<absl::string_view> f = absl::StrSplit(lines[i + 1], ',');
    auto number = [&](const char* name, double* out) -> absl::Status {
      const size_t c = column[name];
      if (c >= f.size() || !absl::SimpleAtod(f[c], out) || !std::isfinite(*out)) {
        return absl::InvalidArgumentError(
            absl::StrCat(scenes_path, ": line ", i + 2, ": ", name, " is not a number"));
      }
      return absl::OkStatus();
    };
    ArmTestCase t;
    t.truth = (*sequences)[i];
    double v[10];
    const char* names[10] = {"task_block",  "task_disc",   "block0_x_cm", "block0_y_cm",
                             "block1_x_cm", "block1_y_cm", "disc0_x_cm",  "disc0_y_cm",
                             "disc1_x_cm",  "disc1_y_cm"};
    for (int k = 0; k < 10; ++k) GLEAN_RETURN_IF_ERROR(number(names[k], &v[k]));
    t.scene.task_block = static_cast<int>(v[0]);
    t.scene.task_disc = static_cast<int>(v[1]);
    t.scene.blocks_cm = {{v[2], v[3]}, {v[4], v[5]}};
    t.scene.discs_cm = {{v[6], v[7]}, {v[8], v[9]}};
    tests.push_back(std::move(t));
  }
  return tests;
}

}  // namespace glean::experiments
