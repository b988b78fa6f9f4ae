// The JSON files of the CLI and the experiments: one report message (proto/glean/v1/report.proto)
// printed by protobuf's JSON printer, so the file is valid JSON whatever the values (a NaN
// prints as "NaN").
#ifndef GLEAN_EXPERIMENTS_REPORT_JSON_H_
#define GLEAN_EXPERIMENTS_REPORT_JSON_H_

#include <string>

#include "absl/status/statusor.h"
#include "google/protobuf/message.h"

namespace glean::experiments {

// Indented, with the fields' names as the .proto writes them and every field, zeros and empty
// lists included; ends in a newline.
absl::StatusOr<std::string> ReportJson(const google::protobuf::Message& report);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_REPORT_JSON_H_
