#include "models/codec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "absl/strings/str_cat.h"
#include "models/input_limits.h"

namespace glean::models {

Codec::Codec(std::vector<DimCodec> dims) : dims_(std::move(dims)) {
  // The dims come from files before Validate has seen them: sum in 64 bits and saturate, so an
  // absurd bin count cannot overflow; Validate then refuses it.
  offsets_.reserve(dims_.size());
  int64_t channels = 0;
  for (const DimCodec& d : dims_) {
    offsets_.push_back(static_cast<int>(channels));
    channels = std::min<int64_t>(channels + std::max(d.bins, 0), std::numeric_limits<int>::max());
    uniform_bins_ = uniform_bins_ && d.bins == dims_.front().bins;
  }
  channels_ = static_cast<int>(channels);
}

absl::Status Codec::Validate() const {
  if (dims_.empty()) return absl::InvalidArgumentError("codec: no dimensions");
  if (dims_.size() > static_cast<size_t>(kMaxRawDims)) {
    return absl::InvalidArgumentError(
        absl::StrCat("codec: ", dims_.size(), " dims; at most ", kMaxRawDims));
  }
  for (size_t j = 0; j < dims_.size(); ++j) {
    const DimCodec& d = dims_[j];
    const std::string where = absl::StrCat("codec dim ", j, " ('", d.name, "')");
    if (d.bins < 2 || d.bins > kMaxBins) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": bins = ", d.bins, ", need 2..", kMaxBins));
    }
    if (!std::isfinite(d.min) || !std::isfinite(d.max) || !(d.min < d.max)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": need finite min < max, got min = ", d.min, ", max = ", d.max));
    }
    if (!std::isfinite(d.sigma) || !(d.sigma > 0)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": sigma = ", d.sigma, ", need > 0"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<MatR<double>> Codec::Encode(const Trajectory& raw) const {
  if (raw.cols() != raw_dims()) {
    return absl::InvalidArgumentError(
        absl::StrCat("trajectory has ", raw.cols(), " dims, the codec has ", raw_dims()));
  }
  MatR<double> out(raw.rows(), channels_);
  for (Eigen::Index k = 0; k < raw.rows(); ++k) {
    for (int j = 0; j < raw_dims(); ++j) {
      const DimCodec& d = dims_[j];
      const double x = raw(k, j);
      if (!std::isfinite(x) || x < d.min || x > d.max) {
        return absl::InvalidArgumentError(
            absl::StrCat("step ", k, " dim ", j, " ('", d.name, "'): value ", x,
                         " outside the codec range [", d.min, ", ", d.max, "]"));
      }
      // Subtracting the largest exponent keeps every term representable.
      double best = -INFINITY;
      for (int q = 0; q < d.bins; ++q) {
        const double r = d.reference(q);
        best = std::max(best, -(r - x) * (r - x) / d.sigma);
      }
      double sum = 0;
      for (int q = 0; q < d.bins; ++q) {
        const double r = d.reference(q);
        const double e = std::exp(-(r - x) * (r - x) / d.sigma - best);
        out(k, offsets_[j] + q) = e;
        sum += e;
      }
      for (int q = 0; q < d.bins; ++q) out(k, offsets_[j] + q) /= sum;
    }
  }
  return out;
}

Trajectory Codec::DecodeExpectation(const MatR<double>& encoded) const {
  Trajectory out(encoded.rows(), raw_dims());
  for (Eigen::Index k = 0; k < encoded.rows(); ++k) {
    for (int j = 0; j < raw_dims(); ++j) {
      double x = 0;
      for (int q = 0; q < dims_[j].bins; ++q)
        x += encoded(k, offsets_[j] + q) * dims_[j].reference(q);
      out(k, j) = x;
    }
  }
  return out;
}

Trajectory Codec::DecodeExact(const MatR<double>& encoded) const {
  Trajectory out(encoded.rows(), raw_dims());
  for (Eigen::Index k = 0; k < encoded.rows(); ++k) {
    for (int j = 0; j < raw_dims(); ++j) {
      const DimCodec& d = dims_[j];
      int best_q = 0;
      double best_min = -1;
      for (int q = 0; q + 1 < d.bins; ++q) {
        const double m = std::min(encoded(k, offsets_[j] + q), encoded(k, offsets_[j] + q + 1));
        if (m > best_min) best_min = m, best_q = q;
      }
      const double p0 = encoded(k, offsets_[j] + best_q);
      const double p1 = encoded(k, offsets_[j] + best_q + 1);
      const double mid = 0.5 * (d.reference(best_q) + d.reference(best_q + 1));
      out(k, j) = best_min > 0 ? mid - d.sigma * std::log(p0 / p1) / (2 * d.step()) : mid;
    }
  }
  return out;
}

}  // namespace glean::models
