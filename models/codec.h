// The Gaussian-softmax encoding of raw values (docs/numerics.md sec. 1.2-1.3).
#ifndef GLEAN_MODELS_CODEC_H_
#define GLEAN_MODELS_CODEC_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "models/eigen_types.h"

namespace glean::models {

// One raw dimension: `bins` reference points r_q = linspace(min, max, bins);
// p_q = exp(-(r_q - x)^2 / sigma) / sum_q'(...). Note sigma divides the squared distance.
struct DimCodec {
  std::string name;
  std::string unit;
  double min = 0;
  double max = 1;
  double sigma = 0.005;
  int bins = 10;

  double step() const { return (max - min) / (bins - 1); }
  double reference(int q) const { return min + q * step(); }
};

// The codec of a whole frame: dims are contiguous groups of their bins. A value type.
class Codec {
 public:
  Codec() = default;
  explicit Codec(std::vector<DimCodec> dims);

  // Checks every dim (bins >= 2, min < max, sigma > 0, finite); names the dim and the value.
  absl::Status Validate() const;

  int raw_dims() const { return static_cast<int>(dims_.size()); }
  int channels() const { return channels_; }
  int offset(int dim) const { return offsets_[dim]; }
  const DimCodec& dim(int d) const { return dims_[d]; }
  const std::vector<DimCodec>& dims() const { return dims_; }
  // True when every dim has the same number of bins, so a frame can be viewed as [D, Q].
  bool uniform_bins() const { return uniform_bins_; }

  // Raw [T, D] -> encoded [T, C]. Fails, naming the step, the dim and the value, on a value that
  // is not finite or lies outside [min, max].
  absl::StatusOr<MatR<double>> Encode(const Trajectory& raw) const;

  // The expectation sum_q p_q r_q, which the reference code uses for every decoded output. It is
  // biased toward the centre of the range near the ends.
  Trajectory DecodeExpectation(const MatR<double>& encoded) const;

  // The exact inverse of Encode, from the adjacent pair with the largest min(p_q, p_q+1).
  Trajectory DecodeExact(const MatR<double>& encoded) const;

 private:
  std::vector<DimCodec> dims_;
  std::vector<int> offsets_;
  int channels_ = 0;
  bool uniform_bins_ = true;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_CODEC_H_
