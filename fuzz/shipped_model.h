// What the fuzz targets set up once: the shipped models they check requests and datasets
// against, and quiet protobuf logs (fuzz/protobuf_logs.h).
#ifndef GLEAN_FUZZ_SHIPPED_MODEL_H_
#define GLEAN_FUZZ_SHIPPED_MODEL_H_

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "absl/status/statusor.h"
#include "fuzz/protobuf_logs.h"
#include "models/io/model_file.h"

namespace glean::fuzz {

// The model in model_repository/<name>/1/model.pb; aborts when it does not load, since a
// fuzz run without it checks nothing.
inline const models::Model& ShippedModel(const std::string& name) {
  const std::string path =
      std::string(GLEAN_SOURCE_DIR) + "/model_repository/" + name + "/1/model.pb";
  absl::StatusOr<models::Model> model = models::ReadModelFile(path);
  if (!model.ok()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), std::string(model.status().message()).c_str());
    std::abort();
  }
  // Never freed: the fuzz targets keep it in a global pointer for the whole run.
  return *new models::Model(*std::move(model));
}

}  // namespace glean::fuzz

#endif  // GLEAN_FUZZ_SHIPPED_MODEL_H_
