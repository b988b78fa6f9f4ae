// The daemons' log: one line per event on stderr, with a UTC timestamp, a level and the program,
// e.g. "2026-12-17T16:40:01.123Z INFO glean-server: serving 127.0.0.1:50051". Messages that hold
// client strings hold them through Quote() (base/quote.h).
#ifndef GLEAN_BASE_LOG_H_
#define GLEAN_BASE_LOG_H_

#include <string>

#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace glean {

enum class LogLevel { kInfo, kWarning, kError };

// Names the program in every line; set once at start (default "glean").
void SetLogProgram(absl::string_view program);

// Writes one line (a newline inside `message` is escaped). Thread-safe: lines never interleave.
void Log(LogLevel level, absl::string_view message);
inline void LogInfo(absl::string_view message) { Log(LogLevel::kInfo, message); }
inline void LogWarning(absl::string_view message) { Log(LogLevel::kWarning, message); }
inline void LogError(absl::string_view message) { Log(LogLevel::kError, message); }

// The line Log writes at `time`, without its newline (for tests).
std::string FormatLogLine(absl::Time time, LogLevel level, absl::string_view program,
                          absl::string_view message);

}  // namespace glean

#endif  // GLEAN_BASE_LOG_H_
