// Parsing protobuf text format with the parser's first error (line, column, what) in the status.
#ifndef GLEAN_MODELS_IO_TEXT_PROTO_H_
#define GLEAN_MODELS_IO_TEXT_PROTO_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/message.h"

namespace glean::models {

// INVALID_ARGUMENT "<what>: line L column C: <message>" when `text` does not parse.
absl::Status ParseTextProto(absl::string_view text, absl::string_view what,
                            google::protobuf::Message* message);

}  // namespace glean::models

#endif  // GLEAN_MODELS_IO_TEXT_PROTO_H_
