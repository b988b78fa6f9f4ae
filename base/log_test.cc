#include "base/log.h"

#include <string>

#include "absl/time/civil_time.h"
#include "base/quote.h"
#include "gtest/gtest.h"

namespace glean {
namespace {

TEST(LogTest, LineHasTimestampLevelAndProgram) {
  const absl::Time t =
      absl::FromCivil(absl::CivilSecond(2026, 12, 17, 16, 40, 1), absl::UTCTimeZone()) +
      absl::Milliseconds(123);
  EXPECT_EQ(FormatLogLine(t, LogLevel::kWarning, "glean-server", "listening"),
            "2026-12-17T16:40:01.123Z WARNING glean-server: listening");
}

TEST(LogTest, NewlinesInAMessageCannotStartALine) {
  const std::string line = FormatLogLine(absl::UnixEpoch(), LogLevel::kInfo, "p", "a\nb\rc");
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.find('\r'), std::string::npos);
  EXPECT_NE(line.find("a\\nb\\rc"), std::string::npos);
}

TEST(QuoteTest, EscapesControlCharactersAndNul) {
  EXPECT_EQ(Quote(std::string("a\nb\0c", 5)), "'a\\nb\\x00\\x63'");
  EXPECT_EQ(Quote("it's"), "'it\\'s'");
}

TEST(QuoteTest, BoundsALongStringAndSaysHowLongItWas) {
  const std::string name(120000, 'x');
  const std::string quoted = Quote(name, 16);
  EXPECT_EQ(quoted, "'xxxxxxxxxxxxxxxx...' (120000 bytes)");
}

}  // namespace
}  // namespace glean
