// Parameter layout, Adam, gradient clipping and initialisers.
#include "common/nn/params.hpp"

#include <Eigen/QR>
#include <cmath>

#include "common/nn/tensor.hpp"
#include "common/util/check.hpp"

namespace srmt::nn {

int64_t ParamLayout::Add(const std::string& name, std::vector<int64_t> shape) {
  SRMT_CHECK(Find(name) == nullptr, "duplicate tensor name '{}'", name);
  TensorInfo t;
  t.name = name;
  t.numel = 1;
  for (int64_t s : shape) t.numel *= s;
  t.shape = std::move(shape);
  t.offset = total_;
  total_ += t.numel;
  tensors_.push_back(std::move(t));
  return tensors_.back().offset;
}

const TensorInfo* ParamLayout::Find(const std::string& name) const {
  for (const TensorInfo& t : tensors_)
    if (t.name == name) return &t;
  return nullptr;
}

const TensorInfo& ParamLayout::At(const std::string& name) const {
  const TensorInfo* t = Find(name);
  SRMT_CHECK(t != nullptr, "no tensor named '{}'", name);
  return *t;
}

template <typename T>
void Adam<T>::Step(T* params, const T* grads, int64_t n_active, const AdamConfig& cfg) {
  SRMT_CHECK_LE(n_active, static_cast<int64_t>(m_.size()));
  ++t_;
  const T b1 = T(cfg.beta1), b2 = T(cfg.beta2);
  const T bc1 = T(1 - std::pow(cfg.beta1, double(t_)));
  const T bc2_sqrt = T(std::sqrt(1 - std::pow(cfg.beta2, double(t_))));
  const T step = T(cfg.lr) / bc1;
  const T eps = T(cfg.eps);
  T* m = m_.data();
  T* v = v_.data();
#pragma omp parallel for simd schedule(static) if (n_active > 100000)
  for (int64_t i = 0; i < n_active; ++i) {
    const T g = grads[i];
    m[i] = b1 * m[i] + (T(1) - b1) * g;
    v[i] = b2 * v[i] + (T(1) - b2) * g * g;
    params[i] -= step * m[i] / (std::sqrt(v[i]) / bc2_sqrt + eps);
  }
}

template <typename T>
double clip_grad_norm(T* grads, int64_t n, double max_norm) {
  double sq = 0;
  for (int64_t i = 0; i < n; ++i) sq += double(grads[i]) * double(grads[i]);
  const double norm = std::sqrt(sq);
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1) MapVec<T>(grads, n) *= T(coef);
  return norm;
}

template <typename T>
void orthogonal_init(T* w, int64_t rows, int64_t cols, double gain, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  const bool tall = rows >= cols;
  const int64_t r = tall ? rows : cols, c = tall ? cols : rows;
  Eigen::MatrixXd a(r, c);
  for (int64_t i = 0; i < r; ++i)
    for (int64_t j = 0; j < c; ++j) a(i, j) = nd(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(r, c);
  const Eigen::MatrixXd rr = qr.matrixQR().topRows(c).template triangularView<Eigen::Upper>();
  for (int64_t j = 0; j < c; ++j)
    if (rr(j, j) < 0) q.col(j) *= -1.0;
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t j = 0; j < cols; ++j) w[i * cols + j] = T(gain * (tall ? q(i, j) : q(j, i)));
}

template <typename T>
void normal_init(T* w, int64_t n, double mean, double std, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(mean, std);
  for (int64_t i = 0; i < n; ++i) w[i] = T(nd(rng));
}

template <typename T>
void uniform_init(T* w, int64_t n, double lo, double hi, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ud(lo, hi);
  for (int64_t i = 0; i < n; ++i) w[i] = T(ud(rng));
}

template class Adam<float>;
template class Adam<double>;
template double clip_grad_norm<float>(float*, int64_t, double);
template double clip_grad_norm<double>(double*, int64_t, double);
template void orthogonal_init<float>(float*, int64_t, int64_t, double, std::mt19937_64&);
template void orthogonal_init<double>(double*, int64_t, int64_t, double, std::mt19937_64&);
template void normal_init<float>(float*, int64_t, double, double, std::mt19937_64&);
template void normal_init<double>(double*, int64_t, double, double, std::mt19937_64&);
template void uniform_init<float>(float*, int64_t, double, double, std::mt19937_64&);
template void uniform_init<double>(double*, int64_t, double, double, std::mt19937_64&);

}  // namespace srmt::nn
