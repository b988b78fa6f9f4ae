// Fuzz target: CSV trajectories (models/csv.h) and the datasets made of them (models/dataset.h),
// checked against a shipped 2D model's codec. Every accepted field is a finite number.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "fuzz/dataset_check.h"
#include "fuzz/fuzz_check.h"
#include "models/csv.h"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  glean::fuzz::DatasetModel();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace m = glean::models;
  const absl::string_view text(reinterpret_cast<const char*>(data), size);
  if (absl::StatusOr<m::CsvTable> table = m::ParseCsv(text); table.ok()) {
    FUZZ_CHECK(table->rows.allFinite(), "every accepted field is finite");
    FUZZ_CHECK(table->rows.cols() == static_cast<int64_t>(table->header.size()),
               "one column per header name");
    (void)m::SequencesFromCsv(*table);
  }
  glean::fuzz::CheckDataset("fuzz.csv", text);
  return 0;
}
