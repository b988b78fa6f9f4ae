#include "models/csv.h"

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "models/input_limits.h"

namespace glean::models {
namespace {

// Parses "s<seq>_d<dim>".
bool ParseSeqDimColumn(absl::string_view name, int* seq, int* dim) {
  if (!absl::ConsumePrefix(&name, "s")) return false;
  const size_t sep = name.find("_d");
  if (sep == absl::string_view::npos) return false;
  return absl::SimpleAtoi(name.substr(0, sep), seq) &&
         absl::SimpleAtoi(name.substr(sep + 2), dim) && *seq >= 0 && *dim >= 0;
}

}  // namespace

absl::StatusOr<CsvTable> ParseCsv(absl::string_view text) {
  CsvTable table;
  std::vector<std::vector<double>> rows;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = absl::StripTrailingAsciiWhitespace(line);
    if (line.empty()) continue;
    std::vector<absl::string_view> fields = absl::StrSplit(line, ',');
    if (table.header.empty()) {
      if (fields.size() > static_cast<size_t>(kMaxCsvColumns)) {
        return absl::InvalidArgumentError(absl::StrCat("csv: the header has ", fields.size(),
                                                       " columns; at most ", kMaxCsvColumns));
      }
      for (absl::string_view f : fields) table.header.emplace_back(absl::StripAsciiWhitespace(f));
      continue;
    }
    // The header fixes the width, so rows times columns bounds the work before it is done.
    if (rows.size() + 1 > static_cast<size_t>(kMaxCsvRows) ||
        static_cast<int64_t>(rows.size() + 1) * static_cast<int64_t>(table.header.size()) >
            kMaxDatasetValues) {
      return absl::InvalidArgumentError(absl::StrCat(
          "csv line ", line_number, ": more than ", rows.size(), " rows of ", table.header.size(),
          " columns; at most ", kMaxCsvRows, " rows and ", kMaxDatasetValues, " values"));
    }
    if (fields.size() != table.header.size()) {
      return absl::InvalidArgumentError(absl::StrCat("csv line ", line_number, ": ", fields.size(),
                                                     " fields, the header has ",
                                                     table.header.size()));
    }
    std::vector<double>& row = rows.emplace_back();
    row.reserve(fields.size());
    for (size_t c = 0; c < fields.size(); ++c) {
      double v;
      const absl::string_view f = absl::StripAsciiWhitespace(fields[c]);
      if (!absl::SimpleAtod(f, &v) || !std::isfinite(v)) {
        return absl::InvalidArgumentError(absl::StrCat("csv line ", line_number, " column '",
                                                       table.header[c], "': '", f,
                                                       "' is not a finite number"));
      }
      row.push_back(v);
    }
  }
  if (table.header.empty()) return absl::InvalidArgumentError("csv: empty file");
  if (rows.empty()) return absl::InvalidArgumentError("csv: a header but no rows");
  table.rows.resize(static_cast<Eigen::Index>(rows.size()),
                    static_cast<Eigen::Index>(table.header.size()));
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < rows[r].size(); ++c) table.rows(r, c) = rows[r][c];
  }
  return table;
}

absl::StatusOr<std::vector<Trajectory>> SequencesFromCsv(const CsvTable& table) {
  const int first = !table.header.empty() && table.header[0] == "t" ? 1 : 0;
  const int columns = static_cast<int>(table.header.size()) - first;
  if (columns <= 0) return absl::InvalidArgumentError("csv: no value columns");
  int seq, dim;
  if (!ParseSeqDimColumn(table.header[first], &seq, &dim)) {
    return std::vector<Trajectory>{table.rows.rightCols(columns)};
  }
  // Dataset layout: columns must run s0_d0..s0_d(D-1), s1_d0, ...
  int dims = 0;
  while (first + dims < static_cast<int>(table.header.size()) &&
         ParseSeqDimColumn(table.header[first + dims], &seq, &dim) && seq == 0) {
    ++dims;
  }
  if (dims == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("csv: column ", first, " is '", table.header[first], "', expected 's0_d0'"));
  }
  if (columns % dims != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("csv: ", columns, " value columns is not a multiple of ", dims, " dims"));
  }
  std::vector<Trajectory> out(columns / dims);
  for (int c = 0; c < columns; ++c) {
    const std::string& name = table.header[first + c];
    if (!ParseSeqDimColumn(name, &seq, &dim) || seq != c / dims || dim != c % dims) {
      return absl::InvalidArgumentError(absl::StrCat("csv: column ", first + c, " is '", name,
                                                     "', expected 's", c / dims, "_d", c % dims,
                                                     "'"));
    }
  }
  for (size_t s = 0; s < out.size(); ++s) out[s] = table.rows.middleCols(first + s * dims, dims);
  return out;
}

std::string TrajectoryToCsv(const Trajectory& trajectory, const std::vector<std::string>& names) {
  std::string out = absl::StrCat("t,", absl::StrJoin(names, ","), "\n");
  for (Eigen::Index k = 0; k < trajectory.rows(); ++k) {
    absl::StrAppend(&out, k);
    for (Eigen::Index j = 0; j < trajectory.cols(); ++j)
      absl::StrAppendFormat(&out, ",%.9g", trajectory(k, j));
    out += "\n";
  }
  return out;
}

std::string SequencesToCsv(const std::vector<Trajectory>& sequences) {
  if (sequences.empty()) return "t\n";
  std::string out = "t";
  for (size_t s = 0; s < sequences.size(); ++s) {
    for (Eigen::Index j = 0; j < sequences[s].cols(); ++j) absl::StrAppend(&out, ",s", s, "_d", j);
  }
  out += "\n";
  for (Eigen::Index k = 0; k < sequences[0].rows(); ++k) {
    absl::StrAppend(&out, k);
    for (const Trajectory& t : sequences) {
      for (Eigen::Index j = 0; j < t.cols(); ++j) absl::StrAppendFormat(&out, ",%.12g", t(k, j));
    }
    out += "\n";
  }
  return out;
}

absl::StatusOr<std::vector<Trajectory>> ReadSequencesCsv(const std::string& path) {
  GLEAN_ASSIGN_OR_RETURN(std::string text, ReadFile(path, kMaxDatasetBytes));
  absl::StatusOr<CsvTable> table = ParseCsv(text);
  if (!table.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", table.status().message()));
  }
  absl::StatusOr<std::vector<Trajectory>> sequences = SequencesFromCsv(*table);
  if (!sequences.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", sequences.status().message()));
  }
  return sequences;
}

}  // namespace glean::models
