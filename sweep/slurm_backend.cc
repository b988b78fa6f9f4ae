#include "sweep/slurm_backend.h"

#include <algorithm>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/progress_line.h"
#include "base/quote.h"
#include "base/status_macros.h"
#include "base/subprocess.h"
#include "sweep/sweep_directory.h"
#include "sweep/trial_runner.h"

namespace glean::sweep {
namespace {

// A word safe inside single quotes in a POSIX shell.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

absl::StatusOr<std::string> WriteScript(const std::string& dir, const SlurmOptions& options) {
  const std::string path = dir + "/slurm/trial.sh";
  const std::vector<std::string> command =
      TrialCommand(options.glean, dir, "-1", "-1");  // placeholders replaced below
  std::vector<std::string> words;
  words.reserve(command.size());
  for (const std::string& w : command) words.push_back(ShellQuote(w));
  words[5] = "\"$SLURM_ARRAY_TASK_ID\"";
  words[7] = "\"${SLURM_CPUS_PER_TASK:-1}\"";
  const std::string script =
      absl::StrCat("#!/bin/sh\n# One trial of a glean sweep, as a task of a Slurm array job.\n",
                   "exec ", absl::StrJoin(words, " "), "\n");
  GLEAN_RETURN_IF_ERROR(MakeDirectories(dir + "/slurm"));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(path, script));
  return path;
}

// The job id from `sbatch --parsable` ("123" or "123;cluster").
absl::StatusOr<std::string> JobId(const CommandOutput& out) {
  std::string id = std::string(absl::StripAsciiWhitespace(out.out));
  id = id.substr(0, id.find(';'));
  int64_t number;
  if (out.exit_code != 0 || !absl::SimpleAtoi(id, &number)) {
    return absl::UnavailableError(
        absl::StrCat("sbatch failed (exit ", out.exit_code, "): ", Quote(out.err + out.out, 400)));
  }
  return id;
}

// True while squeue still lists the job.
absl::StatusOr<bool> JobQueued(const std::string& job) {
  GLEAN_ASSIGN_OR_RETURN(CommandOutput out, RunCommand({"squeue", "-h", "-j", job, "-o", "%i"}));
  if (out.exit_code != 0) {
    // squeue refuses an id it no longer knows: the job ended and was purged.
    if (absl::StrContains(out.err, "Invalid job id")) return false;
    return absl::UnavailableError(absl::StrCat("squeue -j ", job, " failed (exit ", out.exit_code,
                                               "): ", Quote(out.err, 400)));
  }
  return !absl::StripAsciiWhitespace(out.out).empty();
}

// A finished task's state and exit code: sacct's when accounting runs, else scontrol's while
// the controller still holds the job.
std::string TaskState(const std::string& task) {
  absl::StatusOr<CommandOutput> sacct =
      RunCommand({"sacct", "-n", "-P", "-X", "-j", task, "-o", "State,ExitCode"});
  if (sacct.ok() && sacct->exit_code == 0) {
    const std::string line(absl::StripAsciiWhitespace(sacct->out));
    if (!line.empty()) {
      std::vector<std::string> f = absl::StrSplit(line.substr(0, line.find('\n')), '|');
      if (f.size() == 2) return absl::StrCat(f[0], ", exit ", f[1], " (sacct)");
    }
  }
  absl::StatusOr<CommandOutput> show = RunCommand({"scontrol", "-o", "show", "job", task});
  if (show.ok() && show->exit_code == 0) {
    std::string state = "?", exit = "?";
    for (absl::string_view field : absl::StrSplit(show->out, ' ')) {
      if (absl::ConsumePrefix(&field, "JobState=")) state = std::string(field);
      if (absl::ConsumePrefix(&field, "ExitCode=")) exit = std::string(field);
    }
    return absl::StrCat(state, ", exit ", exit, " (scontrol)");
  }
  return "ended without a result (its state is no longer known to Slurm)";
}

// The sweep's last submitted job must have left the queue: two jobs would train the same trials
// into the same directories.
absl::Status CheckNoJobRunning(const std::string& dir) {
  absl::StatusOr<std::string> jobs = ReadFile(dir + "/slurm/jobs.tsv");
  if (!jobs.ok()) return absl::OkStatus();
  std::vector<std::string> lines = absl::StrSplit(*jobs, '\n', absl::SkipEmpty());
  if (lines.size() < 2) return absl::OkStatus();
  const std::string job = lines.back().substr(0, lines.back().find('\t'));
  GLEAN_ASSIGN_OR_RETURN(bool queued, JobQueued(job));
  if (!queued) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat(
      "Slurm job ", job, " of this sweep is still queued or running; wait for it or scancel ", job,
      ", then --resume"));
}

}  // namespace

absl::Status CheckSbatchArgs(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a.rfind("--", 0) != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("--sbatch-arg = ", Quote(a), "; need a long option such as --mem=4G"));
    }
    const std::string name = a.substr(0, a.find('='));
    for (const char* owned :
         {"--array", "--output", "--error", "--parsable", "--chdir", "--wrap"}) {
      if (name == owned) {
        return absl::InvalidArgumentError(
            absl::StrCat("--sbatch-arg = ", Quote(a), "; the sweep sets ", owned, " itself"));
      }
    }
  }
  return absl::OkStatus();
}

std::string ArraySpec(const std::vector<int>& trials) {
  std::vector<int> sorted = trials;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::string> parts;
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i;
    while (j + 1 < sorted.size() && sorted[j + 1] == sorted[j] + 1) ++j;
    parts.push_back(j == i ? absl::StrCat(sorted[i]) : absl::StrCat(sorted[i], "-", sorted[j]));
    i = j + 1;
  }
  return absl::StrJoin(parts, ",");
}

std::vector<std::string> SbatchCommand(const std::string& dir, const std::string& sweep_id,
                                       const std::vector<int>& trials, const SlurmOptions& options,
                                       const std::string& script) {
  std::vector<std::string> argv = {
      "sbatch",
      "--parsable",
      absl::StrCat("--job-name=glean-sweep-", sweep_id),
      absl::StrCat("--array=", ArraySpec(trials)),
      absl::StrCat("--cpus-per-task=", options.cpus_per_task),
      absl::StrCat("--output=", dir, "/trials/%a/slurm-%A_%a.out"),
      absl::StrCat("--chdir=", dir),
  };
  if (!options.partition.empty()) argv.push_back("--partition=" + options.partition);
  if (!options.time.empty()) argv.push_back("--time=" + options.time);
  argv.insert(argv.end(), options.sbatch_args.begin(), options.sbatch_args.end());
  argv.push_back(script);
  return argv;
}

absl::Status RunTrialsOnSlurm(const std::string& dir, const std::string& sweep_id,
                              const std::vector<int>& trials, const SlurmOptions& options) {
  if (trials.empty()) return absl::OkStatus();
  GLEAN_RETURN_IF_ERROR(CheckSbatchArgs(options.sbatch_args));
  GLEAN_RETURN_IF_ERROR(CheckNoJobRunning(dir));
  GLEAN_ASSIGN_OR_RETURN(std::string script, WriteScript(dir, options));
  const std::vector<std::string> argv = SbatchCommand(dir, sweep_id, trials, options, script);
  GLEAN_ASSIGN_OR_RETURN(CommandOutput submitted, RunCommand(argv));
  GLEAN_ASSIGN_OR_RETURN(std::string job, JobId(submitted));
  const std::string log_path = dir + "/slurm/jobs.tsv";
  std::string jobs = ReadFile(log_path).value_or("job\tarray\tsubmitted\tcommand\n");
  absl::StrAppend(&jobs, job, "\t", ArraySpec(trials), "\t",
                  absl::FormatTime(absl::RFC3339_sec, absl::Now(), absl::UTCTimeZone()), "\t",
                  absl::StrJoin(argv, " "), "\n");
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(log_path, jobs));
  std::fprintf(stderr, "submitted Slurm job %s: array %s (%zu task%s)\n", job.c_str(),
               ArraySpec(trials).c_str(), trials.size(), trials.size() == 1 ? "" : "s");

  const absl::Time start = absl::Now();
  ProgressLine progress(0, static_cast<int64_t>(trials.size()), "trials");
  int reported = -1;
  int squeue_failures = 0;  // in a row: a controller restarting is not the job's end
  for (;;) {
    absl::StatusOr<bool> asked = JobQueued(job);
    if (!asked.ok()) {
      if (++squeue_failures >= 5) {
        return absl::UnavailableError(absl::StrCat(asked.status().message(),
                                                   " (5 times in a row; Slurm job ", job,
                                                   " may still run: wait for it or scancel it, "
                                                   "then --resume)"));
      }
      std::fprintf(stderr, "%s; asking again\n", std::string(asked.status().message()).c_str());
      absl::SleepFor(options.poll);
      continue;
    }
    squeue_failures = 0;
    const bool queued = *asked;
    const int done = static_cast<int>(trials.size() - UnscoredTrials(dir, trials).size());
    if (done != reported) progress.Update(done, absl::StrCat("Slurm job ", job));
    reported = done;
    if (!queued) break;
    const bool stop = options.stop_requested != nullptr && options.stop_requested->load();
    const bool late =
        options.timeout > absl::ZeroDuration() && absl::Now() - start > options.timeout;
    if (stop || late) {
      (void)RunCommand({"scancel", job});
      progress.Finish();
      return stop ? absl::CancelledError(absl::StrCat("stopped; cancelled Slurm job ", job,
                                                      "; --resume resubmits the unfinished trials"))
                  : absl::DeadlineExceededError(
                        absl::StrCat("Slurm job ", job, " still queued or running after ",
                                     absl::FormatDuration(options.timeout), "; cancelled it"));
    }
    absl::SleepFor(options.poll);
  }
  progress.Finish();
  const std::vector<int> failed = UnscoredTrials(dir, trials);
  if (failed.empty()) return absl::OkStatus();
  std::vector<std::string> lines;
  for (int trial : failed) {
    const std::string task = absl::StrCat(job, "_", trial);
    const std::string log = absl::StrCat(TrialDir(dir, trial), "/slurm-", task, ".out");
    lines.push_back(absl::StrCat("trial ", trial, " (task ", task, "): ", TaskState(task), "; ",
                                 log, " ends:\n", TailOfFile(log, 5)));
  }
  return absl::AbortedError(absl::StrCat(failed.size(), " of ", trials.size(),
                                         " tasks failed (--resume resubmits only those):\n",
                                         absl::StrJoin(lines, "\n")));
}

}  // namespace glean::sweep
