// Tests of the CSV reader and writers of raw trajectories.
#include "models/csv.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "models/eigen_types.h"
#include "tests/testing/status_testing.h"

namespace glean::models {
namespace {

using ::glean::testing::HasError;

// Parses `text` and splits it into sequences, failing the test on an error.
std::vector<Trajectory> Sequences(absl::string_view text) {
  auto table = ParseCsv(text);
  EXPECT_TRUE(table.ok()) << table.status();
  if (!table.ok()) return {};
  auto sequences = SequencesFromCsv(*table);
  EXPECT_TRUE(sequences.ok()) << sequences.status();
  if (!sequences.ok()) return {};
  return *std::move(sequences);
}

// The status of SequencesFromCsv on `text`, which must parse.
absl::Status SequencesStatus(absl::string_view text) {
  auto table = ParseCsv(text);
  if (!table.ok()) return table.status();
  return SequencesFromCsv(*table).status();
}

TEST(ParseCsvTest, ReadsTheHeaderAndTheRows) {
  auto table = ParseCsv("t, a ,b\n0,1.5,-2\n1, 3e2 ,0.25\n");
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->header, (std::vector<std::string>{"t", "a", "b"}));
  ASSERT_EQ(table->rows.rows(), 2);
  ASSERT_EQ(table->rows.cols(), 3);
  EXPECT_EQ(table->rows(0, 0), 0);
  EXPECT_EQ(table->rows(0, 1), 1.5);
  EXPECT_EQ(table->rows(0, 2), -2);
  EXPECT_EQ(table->rows(1, 0), 1);
  EXPECT_EQ(table->rows(1, 1), 300);
  EXPECT_EQ(table->rows(1, 2), 0.25);
}

TEST(ParseCsvTest, AcceptsCrlfLineEndsBlankLinesAndNoFinalNewline) {
  auto table = ParseCsv("x,y\r\n\r\n1,2\r\n\n3,4");
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->header, (std::vector<std::string>{"x", "y"}));
  ASSERT_EQ(table->rows.rows(), 2);
  EXPECT_EQ(table->rows(1, 0), 3);
  EXPECT_EQ(table->rows(1, 1), 4);
}

TEST(ParseCsvTest, RejectsANonNumberNamingTheLineAndTheColumn) {
  EXPECT_TRUE(HasError(ParseCsv("t,x,y\n0,1,2\n1,abc,3\n").status(),
                       absl::StatusCode::kInvalidArgument, {"line 3", "column 'x'", "'abc'"}));
}

TEST(ParseCsvTest, CountsBlankLinesInTheLineNumber) {
  EXPECT_TRUE(HasError(ParseCsv("x,y\n\n\n1,2\n3,abc\n").status(),
                       absl::StatusCode::kInvalidArgument, {"line 5", "column 'y'", "'abc'"}));
}

TEST(ParseCsvTest, RejectsAnEmptyField) {
  EXPECT_TRUE(HasError(ParseCsv("x,y\n1,\n").status(), absl::StatusCode::kInvalidArgument,
                       {"line 2", "column 'y'", "not a finite number"}));
}

TEST(ParseCsvTest, RejectsNaNNamingTheLineAndTheColumn) {
  for (const char* nan : {"nan", "NaN", "-nan"}) {
    const std::string text = std::string("t,x,y\n0,0.5,") + nan + "\n";
    EXPECT_TRUE(HasError(ParseCsv(text).status(), absl::StatusCode::kInvalidArgument,
                         {"line 2", "column 'y'", nan, "not a finite number"}))
        << nan;
  }
}

TEST(ParseCsvTest, RejectsInfinityNamingTheLineAndTheColumn) {
  for (const char* inf : {"inf", "-inf", "Infinity", "1e999"}) {
    const std::string text = std::string("t,x,y\n0,0.5,0.5\n1,") + inf + ",0.5\n";
    EXPECT_TRUE(HasError(ParseCsv(text).status(), absl::StatusCode::kInvalidArgument,
                         {"line 3", "column 'x'", inf, "not a finite number"}))
        << inf;
  }
}

TEST(ParseCsvTest, RejectsARaggedRowNamingTheLine) {
  EXPECT_TRUE(HasError(ParseCsv("t,x,y\n0,1,2\n1,2\n").status(), absl::StatusCode::kInvalidArgument,
                       {"line 3", "2 fields", "header has 3"}));
  EXPECT_TRUE(HasError(ParseCsv("t,x,y\n0,1,2,3\n").status(), absl::StatusCode::kInvalidArgument,
                       {"line 2", "4 fields", "header has 3"}));
}

TEST(ParseCsvTest, RejectsAnEmptyFile) {
  for (const char* text : {"", "\n", "\n\n  \n", "\r\n"}) {
    EXPECT_TRUE(
        HasError(ParseCsv(text).status(), absl::StatusCode::kInvalidArgument, {"empty file"}))
        << "'" << text << "'";
  }
}

TEST(ParseCsvTest, RejectsAHeaderWithNoRows) {
  for (const char* text : {"t,x,y", "t,x,y\n", "t,x,y\n\n\n"}) {
    EXPECT_TRUE(HasError(ParseCsv(text).status(), absl::StatusCode::kInvalidArgument,
                         {"header but no rows"}))
        << "'" << text << "'";
  }
}

TEST(SequencesFromCsvTest, SplitsTheDatasetLayoutIntoSequences) {
  const std::vector<Trajectory> sequences = Sequences(
      "t,s0_d0,s0_d1,s1_d0,s1_d1\n"
      "0,0.1,0.2,0.3,0.4\n"
      "1,0.5,0.6,0.7,0.8\n"
      "2,0.9,1.0,0.0,0.05\n");
  ASSERT_EQ(sequences.size(), 2u);
  Trajectory want0(3, 2), want1(3, 2);
  want0 << 0.1, 0.2, 0.5, 0.6, 0.9, 1.0;
  want1 << 0.3, 0.4, 0.7, 0.8, 0.0, 0.05;
  EXPECT_EQ(sequences[0], want0);
  EXPECT_EQ(sequences[1], want1);
}

TEST(SequencesFromCsvTest, ReadsTheDatasetLayoutWithoutATimeColumn) {
  const std::vector<Trajectory> sequences = Sequences("s0_d0,s1_d0,s2_d0\n1,2,3\n4,5,6\n");
  ASSERT_EQ(sequences.size(), 3u);
  for (int s = 0; s < 3; ++s) {
    ASSERT_EQ(sequences[s].rows(), 2) << "sequence " << s;
    ASSERT_EQ(sequences[s].cols(), 1) << "sequence " << s;
    EXPECT_EQ(sequences[s](0, 0), 1 + s);
    EXPECT_EQ(sequences[s](1, 0), 4 + s);
  }
}

TEST(SequencesFromCsvTest, ReadsTheTrajectoryLayoutAsOneSequence) {
  const std::vector<Trajectory> sequences = Sequences("x,y\n0.1,0.2\n0.3,0.4\n0.5,0.6\n");
  ASSERT_EQ(sequences.size(), 1u);
  Trajectory want(3, 2);
  want << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  EXPECT_EQ(sequences[0], want);
}

TEST(SequencesFromCsvTest, DropsALeadingTimeColumnOfTheTrajectoryLayout) {
  const std::vector<Trajectory> sequences = Sequences("t,x,y\n0,0.1,0.2\n1,0.3,0.4\n");
  ASSERT_EQ(sequences.size(), 1u);
  Trajectory want(2, 2);
  want << 0.1, 0.2, 0.3, 0.4;
  EXPECT_EQ(sequences[0], want);
}

TEST(SequencesFromCsvTest, RejectsATableWithOnlyATimeColumn) {
  EXPECT_TRUE(HasError(SequencesStatus("t\n0\n1\n"), absl::StatusCode::kInvalidArgument,
                       {"no value columns"}));
}

TEST(SequencesFromCsvTest, RejectsDatasetColumnsOutOfOrder) {
  EXPECT_TRUE(HasError(SequencesStatus("t,s0_d0,s0_d1,s1_d1,s1_d0\n0,1,2,3,4\n"),
                       absl::StatusCode::kInvalidArgument, {"column 3", "'s1_d1'", "'s1_d0'"}));
  EXPECT_TRUE(HasError(SequencesStatus("t,s0_d0,s0_d1,s2_d0,s2_d1\n0,1,2,3,4\n"),
                       absl::StatusCode::kInvalidArgument, {"column 3", "'s2_d0'", "'s1_d0'"}));
  EXPECT_TRUE(HasError(SequencesStatus("t,s0_d1,s0_d0\n0,1,2\n"),
                       absl::StatusCode::kInvalidArgument, {"column 1", "'s0_d1'", "'s0_d0'"}));
  EXPECT_TRUE(HasError(SequencesStatus("t,s0_d0,s0_d1,s1_d0,x\n0,1,2,3,4\n"),
                       absl::StatusCode::kInvalidArgument, {"column 4", "'x'", "'s1_d1'"}));
}

TEST(SequencesFromCsvTest, RejectsDatasetColumnsThatDoNotStartAtSequenceZero) {
  EXPECT_TRUE(HasError(SequencesStatus("t,s1_d0,s1_d1\n0,1,2\n"),
                       absl::StatusCode::kInvalidArgument, {"s1_d0"}));
}

TEST(SequencesFromCsvTest, RejectsAColumnCountThatIsNotAMultipleOfTheDims) {
  EXPECT_TRUE(HasError(SequencesStatus("t,s0_d0,s0_d1,s1_d0\n0,1,2,3\n"),
                       absl::StatusCode::kInvalidArgument, {"3 value columns", "2 dims"}));
}

TEST(CsvWriterTest, TrajectoryToCsvRoundTripsThroughTheParser) {
  Trajectory trajectory(4, 3);
  trajectory << 0, 1, -2.5, 0.125, 1e-7, 123456.789, 0.333333333, -0.1, 7, 1, 2, 3;
  const std::string text = TrajectoryToCsv(trajectory, {"x", "y", "z"});
  EXPECT_EQ(text.substr(0, text.find('\n')), "t,x,y,z");
  auto table = ParseCsv(text);
  ASSERT_TRUE(table.ok()) << table.status();
  ASSERT_EQ(table->rows.rows(), 4);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(table->rows(k, 0), k) << "the t column of step " << k;
  const std::vector<Trajectory> sequences = Sequences(text);
  ASSERT_EQ(sequences.size(), 1u);
  ASSERT_EQ(sequences[0].rows(), 4);
  ASSERT_EQ(sequences[0].cols(), 3);
  for (int k = 0; k < 4; ++k) {
    for (int j = 0; j < 3; ++j) {
      // 9 significant digits.
      EXPECT_NEAR(sequences[0](k, j), trajectory(k, j),
                  1e-9 * std::max(1.0, std::abs(trajectory(k, j))))
          << "step " << k << " dim " << j;
    }
  }
}

TEST(CsvWriterTest, SequencesToCsvRoundTripsThroughTheParser) {
  std::vector<Trajectory> sequences;
  for (int s = 0; s < 3; ++s) {
    Trajectory t(5, 2);
    for (int k = 0; k < 5; ++k) {
      t(k, 0) = 0.1 * s + 0.01 * k + 1.0 / 7;
      t(k, 1) = 1 - 0.123456789012 * k / (s + 1);
    }
    sequences.push_back(t);
  }
  const std::string text = SequencesToCsv(sequences);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t,s0_d0,s0_d1,s1_d0,s1_d1,s2_d0,s2_d1");
  const std::vector<Trajectory> parsed = Sequences(text);
  ASSERT_EQ(parsed.size(), sequences.size());
  for (size_t s = 0; s < sequences.size(); ++s) {
    ASSERT_EQ(parsed[s].rows(), 5) << "sequence " << s;
    ASSERT_EQ(parsed[s].cols(), 2) << "sequence " << s;
    for (int k = 0; k < 5; ++k) {
      for (int j = 0; j < 2; ++j) {
        // 12 significant digits.
        EXPECT_NEAR(parsed[s](k, j), sequences[s](k, j), 1e-11)
            << "sequence " << s << " step " << k << " dim " << j;
      }
    }
  }
}

TEST(CsvWriterTest, SequencesToCsvOfNoSequencesIsAHeaderOnly) {
  EXPECT_EQ(SequencesToCsv({}), "t\n");
  EXPECT_TRUE(HasError(ParseCsv(SequencesToCsv({})).status(), absl::StatusCode::kInvalidArgument,
                       {"no rows"}));
}

TEST(CsvTest, ParsesTheReferenceTrainingSet) {
  auto text = ReadFile(GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.csv");
  ASSERT_TRUE(text.ok()) << text.status();
  const std::vector<Trajectory> sequences = Sequences(*text);
  ASSERT_EQ(sequences.size(), 60u);
  for (size_t s = 0; s < sequences.size(); ++s) {
    ASSERT_EQ(sequences[s].rows(), 30) << "sequence " << s;
    ASSERT_EQ(sequences[s].cols(), 2) << "sequence " << s;
    EXPECT_EQ(sequences[s](0, 0), 0) << "sequence " << s << " starts at x = 0";
    EXPECT_EQ(sequences[s](0, 1), 0) << "sequence " << s << " starts at y = 0";
  }
}

}  // namespace
// A row of `columns` zeros.
std::string ZeroRow(int columns) {
  std::string row;
  for (int c = 0; c < columns; ++c) row += c == 0 ? "0" : ",0";
  return row + "\n";
}

TEST(CsvLimitsTest, RefusesTooManyColumnsAtTheHeader) {
  EXPECT_TRUE(HasError(ParseCsv(ZeroRow(65537) + ZeroRow(65537)).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"the header has 65537 columns; at most 65536"}));
}

TEST(CsvLimitsTest, RefusesTooManyRowsAtTheFirstRowBeyond) {
  std::string text = "x\n";
  for (int r = 0; r < 100001; ++r) text += "0\n";
  EXPECT_TRUE(HasError(ParseCsv(text).status(), absl::StatusCode::kInvalidArgument,
                       {"csv line 100002", "at most 100000 rows"}));
}

TEST(CsvLimitsTest, RefusesTooManyValuesBeforeParsingThem) {
  // 4096 columns of 4097 rows: 2^24 + 4096 values, over the bound by one row.
  std::string text;
  const std::string row = ZeroRow(4096);
  text.reserve(row.size() * 4098);
  for (int r = 0; r < 4098; ++r) text += row;
  EXPECT_TRUE(HasError(ParseCsv(text).status(), absl::StatusCode::kInvalidArgument,
                       {"csv line 4098", "16777216 values"}));
}

}  // namespace glean::models
