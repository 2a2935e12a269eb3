// Named tensors in one contiguous buffer: parameters, gradients and Adam moments share a layout.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace srmt::nn {

struct TensorInfo {
  std::string name;
  std::vector<int64_t> shape;
  int64_t offset = 0;
  int64_t numel = 0;
};

// The order and shapes of a model's tensors; offsets are assigned in insertion order.
class ParamLayout {
 public:
  // Returns the new tensor's offset.
  int64_t Add(const std::string& name, std::vector<int64_t> shape);
  const std::vector<TensorInfo>& tensors() const { return tensors_; }
  int64_t total() const { return total_; }
  // nullptr if absent.
  const TensorInfo* Find(const std::string& name) const;
  // Throws util::CheckError if absent.
  const TensorInfo& At(const std::string& name) const;

 private:
  std::vector<TensorInfo> tensors_;
  int64_t total_ = 0;
};

struct AdamConfig {
  double lr = 1e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-6;
};

// torch.optim.Adam (no weight decay, no amsgrad); moments m and v live in two buffers laid
// out like the parameters.
template <typename T>
class Adam {
 public:
  explicit Adam(int64_t n = 0) : m_(n, T(0)), v_(n, T(0)) {}
  // Updates params[0, n_active): tensors past n_active have always-zero gradients, for which
  // Adam's update is exactly zero, so skipping them is exact.
  void Step(T* params, const T* grads, int64_t n_active, const AdamConfig& cfg);
  int64_t step() const { return t_; }
  std::vector<T>& m() { return m_; }
  std::vector<T>& v() { return v_; }
  void set_step(int64_t t) { t_ = t; }

 private:
  std::vector<T> m_, v_;
  int64_t t_ = 0;
};

// torch.nn.utils.clip_grad_norm_: scales grads by max_norm/(norm+1e-6) when that is < 1.
// Returns the norm before clipping.
template <typename T>
double clip_grad_norm(T* grads, int64_t n, double max_norm);

// torch.nn.init.orthogonal_ on a (rows, cols) view of w, times gain.
template <typename T>
void orthogonal_init(T* w, int64_t rows, int64_t cols, double gain, std::mt19937_64& rng);
template <typename T>
void normal_init(T* w, int64_t n, double mean, double std, std::mt19937_64& rng);
template <typename T>
void uniform_init(T* w, int64_t n, double lo, double hi, std::mt19937_64& rng);

}  // namespace srmt::nn
