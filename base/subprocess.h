// Child processes: a command run to its end with its output captured, or started in the
// background with its output appended to a log file. POSIX fork/exec; the argv is passed as it
// is, never through a shell.
#ifndef GLEAN_BASE_SUBPROCESS_H_
#define GLEAN_BASE_SUBPROCESS_H_

#include <sys/types.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace glean {

struct CommandOutput {
  int exit_code = 0;  // 128 + N when killed by signal N
  std::string out, err;
};

// Runs argv[0] (looked up on PATH) to its end. NOT_FOUND when it cannot be started; a non-zero
// exit is a result, not an error. Output past 16 MiB per stream is dropped.
absl::StatusOr<CommandOutput> RunCommand(const std::vector<std::string>& argv);

// Starts argv with stdin from /dev/null and stdout and stderr appended to `log_path`.
absl::StatusOr<pid_t> StartProcess(const std::vector<std::string>& argv,
                                   absl::string_view log_path);

// Waits for `pid` and returns its exit code (128 + N when killed by signal N).
absl::StatusOr<int> WaitProcess(pid_t pid);

// Whether `pid` has ended, without waiting; its exit code into `exit_code` when it has.
absl::StatusOr<bool> ProcessEnded(pid_t pid, int* exit_code);

// The absolute path of the running executable (/proc/self/exe).
absl::StatusOr<std::string> SelfExecutable();

// The last `lines` lines of the file at `path` ("" when it cannot be read).
std::string TailOfFile(absl::string_view path, int lines);

}  // namespace glean

#endif  // GLEAN_BASE_SUBPROCESS_H_
