#include "base/log.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"

namespace glean {
namespace {

absl::Mutex g_log_mu;
std::string* g_program ABSL_GUARDED_BY(g_log_mu) = nullptr;

const char* LevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kInfo:
      return "INFO";
    case LogLevel::kWarning:
      return "WARNING";
    case LogLevel::kError:
      return "ERROR";
  }
  return "INFO";
}

}  // namespace

void SetLogProgram(absl::string_view program) {
  absl::MutexLock lock(&g_log_mu);
  delete g_program;
  g_program = new std::string(program);
}

std::string FormatLogLine(absl::Time time, LogLevel level, absl::string_view program,
                          absl::string_view message) {
  // A message is one line whatever it holds: a stray newline or CR cannot start a forged line.
  const std::string one_line = absl::StrReplaceAll(message, {{"\n", "\\n"}, {"\r", "\\r"}});
  return absl::StrCat(absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", time, absl::UTCTimeZone()), " ",
                      LevelName(level), " ", program, ": ", one_line);
}

void Log(LogLevel level, absl::string_view message) {
  const absl::Time now = absl::Now();
  absl::MutexLock lock(&g_log_mu);
  const std::string line =
      FormatLogLine(now, level, g_program != nullptr ? *g_program : "glean", message);
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

}  // namespace glean
