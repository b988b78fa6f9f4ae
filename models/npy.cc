#include "models/npy.h"

#include <cstring>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "models/input_limits.h"

namespace glean::models {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr int64_t kMaxElements = kMaxDatasetValues;

absl::Status Bad(absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("npy: ", what));
}

// Finds the value text of `'key':` in a Python dict literal, up to the next top-level comma.
absl::StatusOr<std::string> DictValue(absl::string_view header, absl::string_view key) {
  const std::string quoted = absl::StrCat("'", key, "'");
  const size_t at = header.find(quoted);
  if (at == absl::string_view::npos) return Bad(absl::StrCat("header has no '", key, "' key"));
  size_t pos = header.find(':', at + quoted.size());
  if (pos == absl::string_view::npos)
    return Bad(absl::StrCat("header key '", key, "' has no value"));
  ++pos;
  int depth = 0;
  size_t end = pos;
  for (; end < header.size(); ++end) {
    const char c = header[end];
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if ((c == ',' && depth == 0) || (c == '}' && depth == 0)) break;
  }
  return std::string(absl::StripAsciiWhitespace(header.substr(pos, end - pos)));
}

}  // namespace

absl::StatusOr<NpyArray> ParseNpy(absl::string_view bytes) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, 6) != 0) {
    return Bad("not a .npy file (bad magic)");
  }
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len, header_start;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) return Bad("truncated header");
    header_len = 0;
    for (int i = 0; i < 4; ++i)
      header_len |= size_t{static_cast<unsigned char>(bytes[8 + i])} << (8 * i);
    header_start = 12;
  } else {
    return Bad(absl::StrCat("unsupported format version ", major));
  }
  if (bytes.size() < header_start + header_len) {
    return Bad(absl::StrCat("truncated header: needs ", header_len, " bytes, file has ",
                            bytes.size() - header_start));
  }
  const absl::string_view header = bytes.substr(header_start, header_len);

  std::string descr, fortran, shape_text;
  {
    auto v = DictValue(header, "descr");
    if (!v.ok()) return v.status();
    descr = *v;
    v = DictValue(header, "fortran_order");
    if (!v.ok()) return v.status();
    fortran = *v;
    v = DictValue(header, "shape");
    if (!v.ok()) return v.status();
    shape_text = *v;
  }
  if (descr != "'<f8'") {
    return Bad(
        absl::StrCat("dtype ", descr, " is not supported; need '<f8' (little-endian float64)"));
  }
  if (fortran != "False") return Bad(absl::StrCat("fortran_order is ", fortran, "; need False"));
  if (shape_text.size() < 2 || shape_text.front() != '(' || shape_text.back() != ')') {
    return Bad(absl::StrCat("malformed shape ", shape_text));
  }
  NpyArray out;
  int64_t count = 1;
  for (absl::string_view part :
       absl::StrSplit(absl::string_view(shape_text).substr(1, shape_text.size() - 2), ',')) {
    part = absl::StripAsciiWhitespace(part);
    if (part.empty()) continue;
    int64_t n;
    if (!absl::SimpleAtoi(part, &n) || n < 0)
      return Bad(absl::StrCat("malformed shape ", shape_text));
    if (n > 0 && count > kMaxElements / n)
      return Bad(absl::StrCat("shape ", shape_text, " is too large"));
    count *= n;
    out.shape.push_back(n);
  }
  const size_t data_start = header_start + header_len;
  const size_t expected = static_cast<size_t>(count) * sizeof(double);
  if (bytes.size() - data_start != expected) {
    return Bad(absl::StrCat("payload is ", bytes.size() - data_start, " bytes; shape ", shape_text,
                            " needs ", expected,
                            bytes.size() - data_start < expected ? " (truncated)" : ""));
  }
  out.values.resize(count);
  // An empty array's data() may be null, which memcpy must not be given even for 0 bytes.
  if (expected > 0)
    std::memcpy(out.values.data(), bytes.data() + data_start, expected);  // little-endian x86-64
  return out;
}

std::string SerializeNpy(const NpyArray& array) {
  std::string shape = absl::StrJoin(array.shape, ", ");
  if (array.shape.size() == 1) shape += ",";
  std::string header =
      absl::StrCat("{'descr': '<f8', 'fortran_order': False, 'shape': (", shape, "), }");
  // Pad with spaces so that the data starts on a 64-byte boundary, ending in a newline.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::string out(kMagic, 6);
  out.push_back('\x01');
  out.push_back('\x00');
  out.push_back(static_cast<char>(header.size() & 0xff));
  out.push_back(static_cast<char>(header.size() >> 8));
  out += header;
  if (!array.values.empty()) {
    out.append(reinterpret_cast<const char*>(array.values.data()),
               array.values.size() * sizeof(double));
  }
  return out;
}

}  // namespace glean::models
