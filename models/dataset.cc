#include "models/dataset.h"

#include <cmath>
#include <cstring>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "models/csv.h"
#include "models/input_limits.h"
#include "models/npy.h"

namespace glean::models {
namespace {

absl::Status WithFile(absl::string_view name, const absl::Status& s) {
  return absl::Status(s.code(), absl::StrCat(name, ": ", s.message()));
}

absl::StatusOr<Dataset> FromEncoded(absl::string_view name, const NpyArray& array,
                                    const Codec& codec, int timesteps) {
  std::vector<int64_t> shape = array.shape;
  if (shape.size() == 2) shape.insert(shape.begin(), 1);
  if (shape.size() != 3) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": shape has ", array.shape.size(), " axes; need [sequences, T, C]"));
  }
  if (shape[1] != timesteps || shape[2] != codec.channels() || shape[0] < 1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: shape [%d, %d, %d] does not fit the model: need [S >= 1, T = %d, C = %d]", name,
        shape[0], shape[1], shape[2], timesteps, codec.channels()));
  }
  Dataset out;
  const int64_t S = shape[0], T = shape[1], C = shape[2];
  for (int64_t s = 0; s < S; ++s) {
    MatR<double> enc(T, C);
    std::memcpy(enc.data(), array.values.data() + s * T * C, sizeof(double) * T * C);
    for (int64_t k = 0; k < T; ++k) {
      for (int j = 0; j < codec.raw_dims(); ++j) {
        double sum = 0;
        for (int q = 0; q < codec.dim(j).bins; ++q) {
          const double v = enc(k, codec.offset(j) + q);
          if (!std::isfinite(v) || v < 0 || v > 1) {
            return absl::InvalidArgumentError(absl::StrCat(name, ": sequence ", s, " step ", k,
                                                           " channel ", codec.offset(j) + q,
                                                           ": value ", v, " is not a probability"));
          }
          sum += v;
        }
        if (std::abs(sum - 1) > 1e-6) {
          return absl::InvalidArgumentError(absl::StrCat(
              name, ": sequence ", s, " step ", k, " dim ", j, ": bins sum to ", sum, ", not 1"));
        }
      }
    }
    out.raw.push_back(codec.DecodeExact(enc));
    out.encoded.push_back(std::move(enc));
  }
  return out;
}

absl::StatusOr<Dataset> FromRaw(absl::string_view name, std::vector<Trajectory> sequences,
                                const Codec& codec, int timesteps) {
  Dataset out;
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (sequences[s].rows() != timesteps || sequences[s].cols() != codec.raw_dims()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: sequence %d is %d x %d; the model needs T = %d steps x D = %d dims", name, s,
          sequences[s].rows(), sequences[s].cols(), timesteps, codec.raw_dims()));
    }
    auto enc = codec.Encode(sequences[s]);
    if (!enc.ok())
      return WithFile(name,
                      absl::Status(enc.status().code(),
                                   absl::StrCat("sequence ", s, " ", enc.status().message())));
    out.encoded.push_back(*std::move(enc));
  }
  out.raw = std::move(sequences);
  return out;
}

}  // namespace

std::string DigestOf(const std::vector<MatR<double>>& sequences) {
  uint64_t h = 14695981039346656037ULL;
  for (const MatR<double>& m : sequences) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(m.data());
    for (size_t i = 0; i < sizeof(double) * m.size(); ++i) h = (h ^ bytes[i]) * 1099511628211ULL;
  }
  return absl::StrFormat("fnv1a64:%016x", h);
}

absl::StatusOr<Dataset> ParseDataset(absl::string_view name, absl::string_view bytes,
                                     const Codec& codec, int timesteps) {
  absl::StatusOr<Dataset> out;
  if (absl::EndsWith(name, ".npy")) {
    auto array = ParseNpy(bytes);
    if (!array.ok()) return WithFile(name, array.status());
    out = FromEncoded(name, *array, codec, timesteps);
  } else if (absl::EndsWith(name, ".csv")) {
    auto table = ParseCsv(bytes);
    if (!table.ok()) return WithFile(name, table.status());
    auto sequences = SequencesFromCsv(*table);
    if (!sequences.ok()) return WithFile(name, sequences.status());
    out = FromRaw(name, *std::move(sequences), codec, timesteps);
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": unknown dataset type; need .npy or .csv"));
  }
  if (out.ok()) out->digest = DigestOf(out->encoded);
  return out;
}

absl::StatusOr<Dataset> LoadDataset(absl::string_view path, const Codec& codec, int timesteps) {
  GLEAN_ASSIGN_OR_RETURN(std::string bytes, ReadFile(path, kMaxDatasetBytes));
  return ParseDataset(path, bytes, codec, timesteps);
}

}  // namespace glean::models
