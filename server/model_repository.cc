#include "server/model_repository.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/quote.h"
#include "models/io/model_file.h"

namespace glean::server {
namespace {

namespace fs = std::filesystem;

// Sorted, for a deterministic scan order.
std::vector<std::string> SubdirectoryNames(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::error_code type_ec;
    if (e.is_directory(type_ec)) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Version directories are positive integers; anything else (a temporary directory an operator is
// still filling, say) is not a version.
bool ParseVersion(const std::string& dir_name, int64_t* version) {
  return !dir_name.empty() && std::all_of(dir_name.begin(), dir_name.end(), ::isdigit) &&
         absl::SimpleAtoi(dir_name, version) && *version > 0;
}

}  // namespace

ModelRepository::ModelRepository(std::string root) : root_(std::move(root)) {}

ScanReport ModelRepository::Scan() {
  absl::MutexLock scan_lock(&scan_mu_);
  ScanReport report;
  std::set<std::string> on_disk;
  for (const std::string& name : SubdirectoryNames(root_)) on_disk.insert(name);
  std::set<std::string> names = on_disk;
  {
    absl::MutexLock lock(&mu_);
    for (const auto& [name, versions] : models_) names.insert(name);
    for (const std::string& name : unloaded_) names.erase(name);
  }
  for (const std::string& name : names) ScanModel(name, &report);
  return report;
}

void ModelRepository::ScanModel(const std::string& name, ScanReport* report) {
  const std::string model_dir = absl::StrCat(root_, "/", name);
  std::map<int64_t, FileStamp> present;
  for (const std::string& dir : SubdirectoryNames(model_dir)) {
    int64_t version;
    if (!ParseVersion(dir, &version)) continue;
    struct stat st;
    const std::string path = absl::StrCat(model_dir, "/", dir, "/model.pb");
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    present[version] = {static_cast<int64_t>(st.st_size),
                        static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
  }
  std::map<int64_t, FileStamp> loaded_stamps;
  {
    absl::MutexLock lock(&mu_);
    auto it = models_.find(name);
    if (it != models_.end()) {
      for (const auto& [version, v] : it->second) loaded_stamps[version] = v.stamp;
    }
  }
  // Read and parse outside mu_, so that plans keep starting while a big model loads.
  std::map<int64_t, Version> fresh;
  for (const auto& [version, stamp] : present) {
    const std::string path = absl::StrCat(model_dir, "/", version, "/model.pb");
    auto loaded = loaded_stamps.find(version);
    if (loaded != loaded_stamps.end() && loaded->second == stamp) continue;
    auto failed = failed_.find(path);
    if (failed != failed_.end() && failed->second == stamp) continue;
    absl::StatusOr<models::Model> model = models::ReadModelFile(path);
    if (!model.ok()) {
      failed_[path] = stamp;
      report->failed.push_back(absl::StrCat(name, "/", version, ": ", model.status().message()));
      continue;
    }
    failed_.erase(path);
    model->name = name;
    fresh[version] = {std::make_shared<const models::Model>(*std::move(model)), stamp};
    report->loaded.push_back(absl::StrCat(name, "/", version));
  }
  absl::MutexLock lock(&mu_);
  std::map<int64_t, Version>& versions = models_[name];
  for (auto it = versions.begin(); it != versions.end();) {
    if (present.count(it->first) == 0) {
      report->removed.push_back(absl::StrCat(name, "/", it->first));
      it = versions.erase(it);
    } else {
      ++it;
    }
  }
  for (auto& [version, v] : fresh) versions[version] = std::move(v);
  if (versions.empty()) models_.erase(name);
}

absl::StatusOr<std::vector<int64_t>> ModelRepository::Load(const std::string& name,
                                                           ScanReport* report) {
  std::error_code ec;
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == ".." ||
      !fs::is_directory(absl::StrCat(root_, "/", name), ec)) {
    return absl::NotFoundError(
        absl::StrCat("name: no model directory ", Quote(name), " in the repository ", root_));
  }
  {
    absl::MutexLock scan_lock(&scan_mu_);
    {
      absl::MutexLock lock(&mu_);
      unloaded_.erase(name);
    }
    ScanModel(name, report);
  }
  const auto listed = List();
  auto it = listed.find(name);
  if (it == listed.end()) {
    return absl::NotFoundError(absl::StrCat("name: model ", Quote(name),
                                            " has no loadable version (",
                                            absl::StrJoin(report->failed, "; "), ")"));
  }
  return it->second;
}

absl::Status ModelRepository::Unload(const std::string& name) {
  absl::MutexLock scan_lock(&scan_mu_);
  absl::MutexLock lock(&mu_);
  if (models_.erase(name) == 0) {
    return absl::NotFoundError(absl::StrCat("name: model ", Quote(name), " is not loaded"));
  }
  unloaded_.insert(name);
  return absl::OkStatus();
}

absl::StatusOr<ServedModel> ModelRepository::Get(const std::string& name, int64_t version) const {
  absl::MutexLock lock(&mu_);
  auto it = models_.find(name);
  if (it == models_.end() || it->second.empty()) {
    return absl::NotFoundError(absl::StrCat("model: no model named ", Quote(name)));
  }
  const auto& versions = it->second;
  auto v = version == 0 ? std::prev(versions.end()) : versions.find(version);
  if (v == versions.end()) {
    return absl::NotFoundError(
        absl::StrCat("version: model ", Quote(name), " has no version ", version));
  }
  return ServedModel{name, v->first, v->second.model};
}

std::map<std::string, std::vector<int64_t>> ModelRepository::List() const {
  absl::MutexLock lock(&mu_);
  std::map<std::string, std::vector<int64_t>> out;
  for (const auto& [name, versions] : models_) {
    for (const auto& [version, v] : versions) out[name].push_back(version);
  }
  return out;
}

int ModelRepository::loaded_models() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(models_.size());
}

}  // namespace glean::server
