// Quiet protobuf logs for the fuzz targets that parse protobuf messages.
#ifndef GLEAN_FUZZ_PROTOBUF_LOGS_H_
#define GLEAN_FUZZ_PROTOBUF_LOGS_H_

#include <string>

#include "google/protobuf/stubs/logging.h"

namespace glean::fuzz {

// Protobuf logs every string field that is not UTF-8 as it parses; a fuzzer parses millions.
inline void SilenceProtobufLogs() {
  google::protobuf::SetLogHandler(
      [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
}

}  // namespace glean::fuzz

#endif  // GLEAN_FUZZ_PROTOBUF_LOGS_H_
