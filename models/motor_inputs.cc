#include "models/motor_inputs.h"

#include <cmath>
#include <limits>

namespace glean::models {

template <typename S>
void SetMotorInputs(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                    int rows, MatR<S>* given) {
  using Row = Eigen::Array<S, 1, Eigen::Dynamic>;
  const Eigen::Index n = u.cols() - rows;
  Row x(n), best(n), sum(n);
  for (size_t m = 0; m < motor_dims.size(); ++m) {
    const DimCodec& d = codec.dim(motor_dims[m]);
    const int c0 = codec.offset(motor_dims[m]);
    const S lo = static_cast<S>(d.min), range = static_cast<S>(d.max - d.min);
    const S inv_sigma = static_cast<S>(1 / d.sigma);
    x = lo + range * (S(1) + (-u.row(m).tail(n).array()).exp()).inverse();
    // The codec's encoding (codec.h), with the largest exponent subtracted.
    best.setConstant(-std::numeric_limits<S>::infinity());
    for (int q = 0; q < d.bins; ++q) {
      auto a = given->row(c0 + q).tail(n).array();
      a = -(static_cast<S>(d.reference(q)) - x).square() * inv_sigma;
      best = best.max(a);
    }
    sum.setZero();
    for (int q = 0; q < d.bins; ++q) {
      auto a = given->row(c0 + q).tail(n).array();
      a = (a - best).exp();
      sum += a;
    }
    sum = sum.inverse();
    for (int q = 0; q < d.bins; ++q) given->row(c0 + q).tail(n).array() *= sum;
  }
}

template <typename S>
void MotorGradient(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                   const MatR<S>& given, const MatR<S>& input_grad, int rows, MatR<S>* grad) {
  using Row = Eigen::Array<S, 1, Eigen::Dynamic>;
  grad->setZero(u.rows(), u.cols());
  const Eigen::Index n = u.cols() - rows;
  Row sig(n), pg(n), dx(n);
  for (size_t m = 0; m < motor_dims.size(); ++m) {
    const DimCodec& d = codec.dim(motor_dims[m]);
    const int c0 = codec.offset(motor_dims[m]);
    const S lo = static_cast<S>(d.min), range = static_cast<S>(d.max - d.min);
    // p_q = softmax_q(a_q), a_q = -(r_q - x)^2 / sigma: dL/dx = sum_q p_q a'_q (g_q - sum p g)
    // with a'_q = 2 (r_q - x) / sigma; x = min + (max - min) sigmoid(u).
    sig = (S(1) + (-u.row(m).tail(n).array()).exp()).inverse();
    pg.setZero();
    for (int q = 0; q < d.bins; ++q)
      pg += given.row(c0 + q).tail(n).array() * input_grad.row(c0 + q).tail(n).array();
    dx.setZero();
    for (int q = 0; q < d.bins; ++q) {
      const S r = static_cast<S>(d.reference(q));
      dx += given.row(c0 + q).tail(n).array() * (S(2) / static_cast<S>(d.sigma)) *
            (r - (lo + range * sig)) * (input_grad.row(c0 + q).tail(n).array() - pg);
    }
    grad->row(m).tail(n).array() = dx * range * sig * (S(1) - sig);
  }
}

template void SetMotorInputs<float>(const Codec&, const std::vector<int>&, const MatR<float>&, int,
                                    MatR<float>*);
template void SetMotorInputs<double>(const Codec&, const std::vector<int>&, const MatR<double>&,
                                     int, MatR<double>*);
template void MotorGradient<float>(const Codec&, const std::vector<int>&, const MatR<float>&,
                                   const MatR<float>&, const MatR<float>&, int, MatR<float>*);
template void MotorGradient<double>(const Codec&, const std::vector<int>&, const MatR<double>&,
                                    const MatR<double>&, const MatR<double>&, int, MatR<double>*);

}  // namespace glean::models
