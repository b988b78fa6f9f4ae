// The models glean-server holds: every version under <root>/<name>/<version>/model.pb, loaded into
// memory and shared read-only with the plans that use them.
#ifndef GLEAN_SERVER_MODEL_REPOSITORY_H_
#define GLEAN_SERVER_MODEL_REPOSITORY_H_

#include <cstdint>
#include <ctime>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "models/model.h"

namespace glean::server {

// One loaded version of a model. The Model stays alive as long as any plan holds it, so a reload
// or an unload never pulls weights from under a running plan.
struct ServedModel {
  std::string name;
  int64_t version = 0;
  std::shared_ptr<const models::Model> model;
};

// What one scan of the repository changed.
struct ScanReport {
  std::vector<std::string> loaded;   // "<name>/<version>"
  std::vector<std::string> removed;  // "<name>/<version>"
  std::vector<std::string> failed;   // "<name>/<version>: <error>"
};

// The repository on disk and the versions loaded from it. A version whose file fails to load is
// reported once per change of the file, and whatever was loaded before keeps serving.
// Thread-safe; owned by the server's main.
class ModelRepository {
 public:
  explicit ModelRepository(std::string root);

  const std::string& root() const { return root_; }

  // Loads new and changed versions and drops versions whose files are gone, for every model
  // that an admin has not unloaded.
  ScanReport Scan() ABSL_LOCKS_EXCLUDED(mu_);

  // Serves `name` again (after UnloadModel) and rescans it. NOT_FOUND when the repository has no
  // such model directory or no loadable version of it.
  absl::StatusOr<std::vector<int64_t>> Load(const std::string& name, ScanReport* report)
      ABSL_LOCKS_EXCLUDED(mu_);
  // Stops serving `name` until Load names it again. NOT_FOUND when it is not loaded.
  absl::Status Unload(const std::string& name) ABSL_LOCKS_EXCLUDED(mu_);

  // `version` 0 means the highest loaded version. NOT_FOUND names what is missing.
  absl::StatusOr<ServedModel> Get(const std::string& name, int64_t version) const
      ABSL_LOCKS_EXCLUDED(mu_);
  // Every loaded model's name with its versions, ascending.
  std::map<std::string, std::vector<int64_t>> List() const ABSL_LOCKS_EXCLUDED(mu_);
  // Loaded model names (each counted once, whatever its versions).
  int loaded_models() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  // The identity of a file's contents as the poll sees them.
  struct FileStamp {
    int64_t size = -1;
    int64_t mtime_ns = -1;
    bool operator==(const FileStamp& o) const { return size == o.size && mtime_ns == o.mtime_ns; }
  };
  struct Version {
    std::shared_ptr<const models::Model> model;
    FileStamp stamp;
  };

  void ScanModel(const std::string& name, ScanReport* report)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(scan_mu_) ABSL_LOCKS_EXCLUDED(mu_);

  const std::string root_;
  // Serialises scans, so that two never load the same files at once.
  absl::Mutex scan_mu_ ABSL_ACQUIRED_BEFORE(mu_);
  mutable absl::Mutex mu_;
  std::map<std::string, std::map<int64_t, Version>> models_ ABSL_GUARDED_BY(mu_);
  std::set<std::string> unloaded_ ABSL_GUARDED_BY(mu_);
  // Files that failed to load, so that an unchanged broken file is reported only once.
  std::map<std::string, FileStamp> failed_ ABSL_GUARDED_BY(scan_mu_);
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_MODEL_REPOSITORY_H_
