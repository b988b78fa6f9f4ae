#include "sweep/local_backend.h"

#include <signal.h>

#include <algorithm>
#include <map>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "base/progress_line.h"
#include "base/status_macros.h"
#include "base/subprocess.h"
#include "sweep/sweep_directory.h"
#include "sweep/trial_runner.h"

namespace glean::sweep {

int ThreadsPerTrial(int cores, int jobs) { return std::max(1, cores / std::max(1, jobs)); }

absl::Status RunTrialsLocally(const std::string& dir, const std::vector<int>& trials,
                              const LocalOptions& options) {
  const int cores =
      options.cores > 0 ? options.cores : std::max(1u, std::thread::hardware_concurrency());
  const int jobs =
      std::min<int>(options.jobs > 0 ? options.jobs : cores, std::max<size_t>(1, trials.size()));
  const std::string threads = absl::StrCat(ThreadsPerTrial(cores, jobs));
  std::fprintf(stderr, "running %zu trial%s, %d at a time with %s threads each\n", trials.size(),
               trials.size() == 1 ? "" : "s", jobs, threads.c_str());
  std::map<pid_t, int> running;  // pid -> trial
  std::vector<std::string> failures;
  size_t next = 0;
  int finished = 0;
  ProgressLine progress(0, static_cast<int64_t>(trials.size()), "trials");
  auto stopping = [&] {
    return options.stop_requested != nullptr && options.stop_requested->load();
  };
  while (next < trials.size() || !running.empty()) {
    while (!stopping() && next < trials.size() && static_cast<int>(running.size()) < jobs) {
      const int trial = trials[next++];
      const std::string log = TrialLogPath(dir, trial);
      GLEAN_ASSIGN_OR_RETURN(
          pid_t pid,
          StartProcess(TrialCommand(options.glean, dir, absl::StrCat(trial), threads), log));
      running[pid] = trial;
    }
    if (stopping()) {
      for (const auto& [pid, trial] : running) ::kill(pid, SIGTERM);
      for (const auto& [pid, trial] : running) (void)WaitProcess(pid);
      progress.Finish();
      return absl::CancelledError(absl::StrCat("stopped with ", trials.size() - finished,
                                               " trials unfinished (each keeps its "
                                               "checkpoint); --resume continues the sweep"));
    }
    absl::SleepFor(absl::Milliseconds(100));
    for (auto it = running.begin(); it != running.end();) {
      int code = 0;
      GLEAN_ASSIGN_OR_RETURN(bool ended, ProcessEnded(it->first, &code));
      if (!ended) {
        ++it;
        continue;
      }
      const int trial = it->second;
      it = running.erase(it);
      ++finished;
      progress.Update(finished, absl::StrCat("trial ", trial, code == 0 ? " done" : " failed"));
      if (code != 0) {
        const std::string log = TrialLogPath(dir, trial);
        failures.push_back(absl::StrCat("trial ", trial, ": exit ", code, "; ", log, " ends:\n",
                                        TailOfFile(log, 5)));
      }
    }
  }
  progress.Finish();
  if (!failures.empty()) {
    return absl::AbortedError(absl::StrCat(failures.size(), " of ", trials.size(),
                                           " trials failed (--resume runs them again):\n",
                                           absl::StrJoin(failures, "\n")));
  }
  return absl::OkStatus();
}

}  // namespace glean::sweep
