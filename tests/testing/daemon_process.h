// A daemon (glean-server, glean-sim) run as a real child process on loopback for a test: started
// with --host 127.0.0.1, --port 0 and --metrics_address 127.0.0.1:0 unless `args` set them, it
// reports its ports through --port_file.
#ifndef GLEAN_TESTS_TESTING_DAEMON_PROCESS_H_
#define GLEAN_TESTS_TESTING_DAEMON_PROCESS_H_

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/atomic_file.h"

namespace glean::testing {

// Owns the child; destruction kills it if it still runs. Not thread-safe.
class DaemonProcess {
 public:
  // Starts `binary` with `args` plus the port flags; stderr goes to `log_path`. Waits (at most
  // 30 s) until the daemon has written its ports; ok() tells whether it did.
  DaemonProcess(const std::string& binary, std::vector<std::string> args,
                const std::string& work_dir)
      : log_path_(work_dir + "/daemon.log") {
    const std::string port_file = work_dir + "/ports.txt";
    ::unlink(port_file.c_str());
    for (const char* flag : {"--host=127.0.0.1", "--port=0", "--metrics_address=127.0.0.1:0"}) {
      const std::string name = std::string(flag).substr(0, std::string(flag).find('=') + 1);
      bool given = false;
      for (const std::string& a : args) given = given || a.rfind(name, 0) == 0;
      if (!given) args.push_back(flag);
    }
    args.insert(args.begin(), binary);
    args.push_back("--port_file=" + port_file);
    // Everything the child needs is prepared before fork: the parent has other threads, so the
    // child may only make async-signal-safe calls.
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = ::fork();
    if (pid_ == 0) {
      if (fd >= 0) ::dup2(fd, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    if (fd >= 0) ::close(fd);
    for (int i = 0; i < 3000 && grpc_port_ == 0; ++i) {
      if (Exited()) return;
      absl::StatusOr<std::string> text = ReadFile(port_file);
      if (text.ok()) {
        for (absl::string_view line : absl::StrSplit(*text, '\n', absl::SkipEmpty())) {
          int value = 0;
          if (absl::ConsumePrefix(&line, "grpc_port=") && absl::SimpleAtoi(line, &value)) {
            grpc_port_ = value;
          } else if (absl::ConsumePrefix(&line, "metrics_port=") &&
                     absl::SimpleAtoi(line, &value)) {
            metrics_port_ = value;
          }
        }
      }
      if (grpc_port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  ~DaemonProcess() {
    if (pid_ > 0 && exit_code_ < 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  bool ok() const { return grpc_port_ != 0; }
  int grpc_port() const { return grpc_port_; }
  int metrics_port() const { return metrics_port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(grpc_port_); }
  const std::string& log_path() const { return log_path_; }
  std::string log() const { return ReadFile(log_path_).value_or(""); }

  void Signal(int signal) { ::kill(pid_, signal); }
  pid_t pid() const { return pid_; }

  // The exit code (128 + signal when killed), waiting at most `timeout`; -1 if it still runs.
  int Wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!Exited() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_code_;
  }

 private:
  bool Exited() {
    if (exit_code_ >= 0) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }

  std::string log_path_;
  pid_t pid_ = -1;
  int exit_code_ = -1;
  int grpc_port_ = 0;
  int metrics_port_ = 0;
};

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_DAEMON_PROCESS_H_
