// Raw trajectories in CSV. Two layouts are read:
//  * the dataset layout: a header `t,s0_d0,s0_d1,...,s1_d0,...`, one row per step, holding
//    several sequences side by side (the reference CSVs);
//  * the trajectory layout: a header of dim names (optionally led by `t`), one row per step.
#ifndef GLEAN_MODELS_CSV_H_
#define GLEAN_MODELS_CSV_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "models/eigen_types.h"

namespace glean::models {

struct CsvTable {
  std::vector<std::string> header;
  MatR<double> rows;  // [rows, columns]
};

// Parses comma-separated numbers under one header line. Fails, naming the line and the column,
// on a field that is not a finite number and on a row whose field count differs from the header.
absl::StatusOr<CsvTable> ParseCsv(absl::string_view text);

// The sequences in a table of either layout (a trajectory-layout table is one sequence).
absl::StatusOr<std::vector<Trajectory>> SequencesFromCsv(const CsvTable& table);

// The sequences of the CSV file at `path`, read, parsed and split as above; a parse error names
// the path before the line and the column.
absl::StatusOr<std::vector<Trajectory>> ReadSequencesCsv(const std::string& path);

// A trajectory-layout CSV: a header of `names`, then one row per step, 9 significant digits.
std::string TrajectoryToCsv(const Trajectory& trajectory, const std::vector<std::string>& names);

// A dataset-layout CSV holding every sequence (all the same shape).
std::string SequencesToCsv(const std::vector<Trajectory>& sequences);

}  // namespace glean::models

#endif  // GLEAN_MODELS_CSV_H_
