#include "experiments/arm_look_ahead.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/progress_line.h"
#include "base/status_macros.h"
#include "base/thread_pool.h"
#include "models/io/model_file.h"
#include "models/look_ahead.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

constexpr int kFirstSensoryDim = sim::kProprioDims;
constexpr char kHeader[] = "model\tversion\tkind\ttest\trmse\tseconds";

std::string Key(const std::string& model, int64_t version, int test) {
  return absl::StrCat(model, "\t", version, "\t", test);
}

std::string ToLine(const LookAheadRun& r) {
  return absl::StrFormat("%s\t%d\t%s\t%d\t%.17g\t%.3f", r.model, r.version, r.kind, r.test, r.rmse,
                         r.seconds);
}

absl::StatusOr<std::vector<LookAheadRun>> ParseRuns(const std::string& path,
                                                    const std::string& text) {
  std::vector<LookAheadRun> runs;
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n', absl::SkipWhitespace());
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<absl::string_view> f = absl::StrSplit(lines[i], '\t');
    LookAheadRun r;
    if (f.size() != 6 || !absl::SimpleAtoi(f[1], &r.version) || !absl::SimpleAtoi(f[3], &r.test) ||
        !absl::SimpleAtod(f[4], &r.rmse) || !std::isfinite(r.rmse) ||
        !absl::SimpleAtod(f[5], &r.seconds)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": line ", i + 1, " is not a look-ahead result: '", lines[i], "'"));
    }
    r.model = std::string(f[0]);
    r.kind = std::string(f[2]);
    runs.push_back(r);
  }
  return runs;
}

absl::StatusOr<models::Model> LoadServedModel(const std::string& repository,
                                              const client::ModelInfo& m) {
  const std::string path = absl::StrFormat("%s/%s/%d/model.pb", repository, m.name, m.version);
  absl::StatusOr<models::Model> model = models::ReadModelFile(path);
  if (!model.ok()) return model.status();
  if (models::ModelKindName(model->kind) != m.kind ||
      (!m.dataset_digest.empty() && model->provenance.dataset_digest != m.dataset_digest)) {
    return absl::FailedPreconditionError(
        absl::StrCat("model_repository: ", path, " (kind ", models::ModelKindName(model->kind),
                     ", data ", model->provenance.dataset_digest, ") is not the model served as ",
                     m.name, " v", m.version, " (kind ", m.kind, ", data ", m.dataset_digest, ")"));
  }
  return model;
}

// look_ahead.tsv rewritten whole (atomically) with the results kept from an earlier run (with
// `resume`), then opened for appending; `done` receives those results.
absl::StatusOr<std::FILE*> OpenLog(const std::string& path, bool resume,
                                   std::vector<LookAheadRun>* done) {
  if (resume) {
    absl::StatusOr<std::string> text = ReadFile(path);
    if (text.ok()) {
      GLEAN_ASSIGN_OR_RETURN(*done, ParseRuns(path, *text));
    }
  }
  std::string log_text = absl::StrCat(kHeader, "\n");
  for (const LookAheadRun& r : *done) absl::StrAppend(&log_text, ToLine(r), "\n");
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(path, log_text));
  std::FILE* log = std::fopen(path.c_str(), "a");
  if (log == nullptr) return absl::InternalError(absl::StrCat("cannot append to ", path));
  return log;
}

// The RMSE of the predictions of frames 1..T-1 on the sensory dims, rescaled to [0, 1] by the
// model's codec range.
double SensoryRmse(const client::ModelInfo& info, const models::Trajectory& predicted,
                   const models::Trajectory& truth) {
  double se = 0;
  int n = 0;
  for (int k = 1; k < truth.rows(); ++k) {
    for (int d = kFirstSensoryDim; d < truth.cols(); ++d) {
      const double range = info.dims[d].max - info.dims[d].min;
      const double e = (predicted(k, d) - truth(k, d)) / range;
      se += e * e;
      ++n;
    }
  }
  return std::sqrt(se / n);
}

}  // namespace

absl::StatusOr<std::vector<LookAheadRun>> RunLookAhead(const std::string& repository,
                                                       const std::vector<client::ModelInfo>& models,
                                                       const std::vector<ArmTestCase>& tests,
                                                       int iterations, const std::string& out_dir,
                                                       bool resume) {
  std::vector<models::Model> files;
  for (const client::ModelInfo& m : models) {
    GLEAN_ASSIGN_OR_RETURN(models::Model model, LoadServedModel(repository, m));
    files.push_back(std::move(model));
  }
  const std::string path = out_dir + "/look_ahead.tsv";
  std::vector<LookAheadRun> done;
  GLEAN_ASSIGN_OR_RETURN(std::FILE * log_file, OpenLog(path, resume, &done));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(log_file, &std::fclose);
  std::set<std::string> have;
  for (const LookAheadRun& r : done) have.insert(Key(r.model, r.version, r.test));

  struct Job {
    int model, test;
  };
  std::vector<Job> jobs;
  for (size_t m = 0; m < models.size(); ++m) {
    for (size_t t = 0; t < tests.size(); ++t) {
      if (have.count(Key(models[m].name, models[m].version, t)) == 0) {
        jobs.push_back({static_cast<int>(m), static_cast<int>(t)});
      }
    }
  }
  std::fprintf(stderr, "one-step look-ahead: %zu models x %zu tests; %zu to do\n", models.size(),
               tests.size(), jobs.size());
  models::LookAheadOptions options;
  if (iterations > 0) options.iterations = iterations;
  absl::Mutex mu;
  absl::Status failure;
  std::vector<LookAheadRun> results = done;
  ProgressLine progress(0, static_cast<int64_t>(jobs.size()), "sequences");
  int finished = 0;
  ThreadPool pool(ThreadPool::HardwareThreads());
  pool.ParallelFor(static_cast<int>(jobs.size()), [&](int i) {
    const Job& job = jobs[i];
    const client::ModelInfo& info = models[job.model];
    const models::Model& model = files[job.model];
    const models::Trajectory& truth = tests[job.test].truth;
    const absl::Time start = absl::Now();
    absl::StatusOr<models::Trajectory> predicted =
        models::PredictOneStepAhead(model, truth, options);
    LookAheadRun run;
    if (predicted.ok()) {
      run.model = info.name, run.version = info.version, run.kind = info.kind;
      run.test = job.test;
      run.rmse = SensoryRmse(info, *predicted, truth);
      run.seconds = absl::ToDoubleSeconds(absl::Now() - start);
    }
    absl::MutexLock lock(&mu);
    if (!predicted.ok()) {
      if (failure.ok()) {
        failure = absl::Status(predicted.status().code(),
                               absl::StrCat(info.name, " v", info.version, ", test ", job.test,
                                            ": ", predicted.status().message()));
      }
      return;
    }
    std::fprintf(log.get(), "%s\n", ToLine(run).c_str());
    std::fflush(log.get());
    results.push_back(run);
    progress.Update(++finished, absl::StrFormat("%s test %d", info.name, job.test));
  });
  progress.Finish();
  if (!failure.ok()) return failure;
  return results;
}

}  // namespace glean::experiments
