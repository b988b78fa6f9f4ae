// The glean CLI (or another of the project's binaries) run as a real child process for a test, its
// output (stdout and stderr) in a log file. Needs GLEAN_BIN_DIR, the build's binary directory.
#ifndef GLEAN_TESTS_TESTING_GLEAN_PROCESS_H_
#define GLEAN_TESTS_TESTING_GLEAN_PROCESS_H_

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <utility>
#include <vector>

#include "base/atomic_file.h"

namespace glean::testing {

// Starts `argv[0] argv[1...]`, its stdout and stderr in `log`; returns its pid.
inline pid_t Spawn(std::vector<std::string> args, const std::string& log) {
  // Prepared before fork: the child of a threaded process may only make async-signal-safe calls.
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

// Starts `glean args...`; returns its pid.
inline pid_t SpawnGlean(std::vector<std::string> args, const std::string& log) {
  args.insert(args.begin(), GLEAN_BIN_DIR "/glean");
  return Spawn(std::move(args), log);
}

// The exit code of the child `pid` once it ends; 128 + the signal if a signal ended it.
inline int WaitExit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Runs `glean args...` to its end; returns its exit code.
inline int RunGlean(std::vector<std::string> args, const std::string& log) {
  return WaitExit(SpawnGlean(std::move(args), log));
}

// A finished run: its exit code and what it printed (stdout and stderr).
struct Finished {
  int exit_code = -1;
  std::string output;
};

// Runs `args[0] args[1...]` to its end, its output through `log`.
inline Finished RunToEnd(std::vector<std::string> args, const std::string& log) {
  Finished finished;
  finished.exit_code = WaitExit(Spawn(std::move(args), log));
  finished.output = ReadFile(log).value_or("");
  return finished;
}

// Runs `binary args...` (a name in GLEAN_BIN_DIR) to its end, its output through `log`.
inline Finished RunBinary(const std::string& binary, std::vector<std::string> args,
                          const std::string& log) {
  args.insert(args.begin(), std::string(GLEAN_BIN_DIR "/") + binary);
  return RunToEnd(std::move(args), log);
}

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_GLEAN_PROCESS_H_
