// Dense layers on Eigen maps; explicitly instantiated for float and double.
#include "common/nn/layers.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>

#include "common/nn/gemm.hpp"
#include "common/nn/tensor.hpp"

namespace srmt::nn {

namespace {
int g_num_threads = 1;
thread_local int t_num_threads = 0;  // this thread's own count; 0: the process's
}

void SetNumThreads(int n) {
  g_num_threads = std::max(1, n);
  Eigen::setNbThreads(g_num_threads);
}
int NumThreads() { return t_num_threads > 0 ? t_num_threads : g_num_threads; }

ThreadCountScope::ThreadCountScope(int n) : previous_(t_num_threads) {
  if (n > 0) t_num_threads = n;
}
ThreadCountScope::~ThreadCountScope() { t_num_threads = previous_; }

void TuneAllocator() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

template <typename T>
void linear_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t N, int64_t C,
                    int64_t OC) {
  MapMat<T> o(out, N, OC);
  o.noalias() = CMapMat<T>(inp, N, C) * CMapMat<T>(weight, OC, C).transpose();
  if (bias) o.rowwise() += CMapRow<T>(bias, OC);
}

template <typename T>
void linear_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                     int64_t N, int64_t C, int64_t OC) {
  // dinp (N,C) += dout (N,OC) * weight (OC,C); dweight (OC,C) += dout' * inp (N,C).
  if (dinp) gemm_nn(dinp, C, dout, OC, 1, weight, C, N, OC, C, true);
  if (dweight) gemm_nn(dweight, C, dout, 1, OC, inp, C, OC, N, C, true);
  if (dbias) add_column_sums(dbias, dout, N, OC);
}

template <typename T>
void conv1d_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t N, int64_t C,
                    int64_t OC) {
  gemm_nn(out, OC, inp, C, 1, weight, OC, N, C, OC, false);  // (N,C) * (C,OC)
  if (bias) MapMat<T>(out, N, OC).rowwise() += CMapRow<T>(bias, OC);
}

template <typename T>
void conv1d_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                     int64_t N, int64_t C, int64_t OC) {
  CMapMat<T> g(dout, N, OC);
  if (dinp) MapMat<T>(dinp, N, C).noalias() += g * CMapMat<T>(weight, C, OC).transpose();
  if (dweight) gemm_nn(dweight, OC, inp, 1, C, dout, OC, C, N, OC, true);  // inp' * dout
  if (dbias) add_column_sums(dbias, dout, N, OC);
}

template <typename T>
void relu_forward(T* out, const T* inp, int64_t n) {
  for (int64_t i = 0; i < n; ++i) out[i] = inp[i] > T(0) ? inp[i] : T(0);
}

template <typename T>
void relu_backward(T* dinp, const T* dout, const T* out, int64_t n) {
  for (int64_t i = 0; i < n; ++i) dinp[i] += out[i] > T(0) ? dout[i] : T(0);
}

// gelu_new(x) = 0.5 x (1 + tanh(u)), u = sqrt(2/pi) (x + 0.044715 x^3), computed as x s with
// s = sigmoid(2u) = 0.5 (1 + tanh(u)): one exp, and accurate to a few ulp of the result in
// the negative tail too, where 1 + tanh(u) would cancel. Blocks of 16 values go through
// Eigen's vectorised exp; the last partial block is padded to a whole one, so every value
// gets the same arithmetic whatever its position or the buffer's alignment.
constexpr double kGeluScale = 0.7978845608028654;  // sqrt(2/pi)
constexpr int kGeluBlock = 16;

template <typename T>
using GeluArray = Eigen::Array<T, kGeluBlock, 1>;

template <typename T>
GeluArray<T> GeluU(const GeluArray<T>& x) {
  return T(kGeluScale) * (x + T(0.044715) * x * x * x);
}

// GCC 12 flags the AVX-512 intrinsics' deliberately undefined start values inside Eigen's
// vectorised exp (_mm512_undefined_*), a known false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
template <typename T>
GeluArray<T> GeluS(const GeluArray<T>& x) {  // sigmoid(2u)
  return T(1) / (T(1) + (T(-2) * GeluU(x)).exp());
}
#pragma GCC diagnostic pop

// Calls f(start, length) on blocks of kGeluBlock values, the last one possibly shorter.
template <typename F>
void ForEachGeluBlock(int64_t n, F&& f) {
  int64_t i = 0;
  for (; i + kGeluBlock <= n; i += kGeluBlock) f(i, kGeluBlock);
  if (i < n) f(i, n - i);
}

// A block of len values; a short one padded with zeros.
template <typename T>
GeluArray<T> LoadBlock(const T* p, int64_t len) {
  if (len == kGeluBlock) return Eigen::Map<const GeluArray<T>, Eigen::Unaligned>(p);
  GeluArray<T> v = GeluArray<T>::Zero();
  std::copy_n(p, len, v.data());
  return v;
}

template <typename T>
void StoreBlock(T* p, const GeluArray<T>& v, int64_t len) {
  if (len == kGeluBlock) {
    Eigen::Map<GeluArray<T>, Eigen::Unaligned> m(p);
    m = v;
  } else {
    std::copy_n(v.data(), len, p);
  }
}

template <typename T>
void gelu_forward(T* out, const T* inp, int64_t n) {
  ForEachGeluBlock(n, [&](int64_t i, int64_t len) {
    const GeluArray<T> x = LoadBlock(inp + i, len);
    StoreBlock(out + i, GeluArray<T>(x * GeluS(x)), len);
  });
}

// d/dx (x s) = s + x s' with s' = 2 s (1 - s) du/dx.
template <typename T>
void gelu_backward(T* dinp, const T* dout, const T* inp, int64_t n) {
  ForEachGeluBlock(n, [&](int64_t i, int64_t len) {
    const GeluArray<T> x = LoadBlock(inp + i, len), s = GeluS(x);
    const GeluArray<T> du = T(kGeluScale) * (T(1) + T(3 * 0.044715) * x * x);
    const GeluArray<T> g = s + T(2) * x * s * (T(1) - s) * du;
    StoreBlock(dinp + i, GeluArray<T>(LoadBlock(dinp + i, len) + g * LoadBlock(dout + i, len)),
               len);
  });
}

template <typename T>
void layernorm_forward(T* out, T* mean, T* rstd, const T* inp, const T* weight, const T* bias,
                       int64_t N, int64_t C, double eps) {
  for (int64_t r = 0; r < N; ++r) {
    CMapRow<T> x(inp + r * C, C);
    const T m = x.mean();
    const T var = (x.array() - m).square().mean();
    const T s = T(1) / std::sqrt(var + T(eps));
    MapRow<T>(out + r * C, C) =
        ((x.array() - m) * s) * CMapRow<T>(weight, C).array() + CMapRow<T>(bias, C).array();
    if (mean) mean[r] = m;
    if (rstd) rstd[r] = s;
  }
}

template <typename T>
void layernorm_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                        const T* mean, const T* rstd, int64_t N, int64_t C) {
  Eigen::Array<T, 1, Eigen::Dynamic> xhat(C), dxhat(C);
  for (int64_t r = 0; r < N; ++r) {
    CMapRow<T> g(dout + r * C, C);
    xhat = (CMapRow<T>(inp + r * C, C).array() - mean[r]) * rstd[r];
    dxhat = g.array() * CMapRow<T>(weight, C).array();
    if (dweight) MapRow<T>(dweight, C).array() += g.array() * xhat;
    if (dbias) MapRow<T>(dbias, C) += g;
    if (dinp) {
      const T mean_d = dxhat.mean();
      const T mean_dx = (dxhat * xhat).mean();
      MapRow<T>(dinp + r * C, C).array() += (dxhat - mean_d - xhat * mean_dx) * rstd[r];
    }
  }
}

template <typename T>
void embedding_forward(T* out, const int32_t* ids, const T* table, int64_t N, int64_t C) {
  for (int64_t i = 0; i < N; ++i) std::copy_n(table + int64_t(ids[i]) * C, C, out + i * C);
}

template <typename T>
void embedding_backward(T* dtable, const T* dout, const int32_t* ids, int64_t N, int64_t C) {
  for (int64_t i = 0; i < N; ++i)
    MapRow<T>(dtable + int64_t(ids[i]) * C, C) += CMapRow<T>(dout + i * C, C);
}

template <typename T>
void dropout_forward(T* out, T* mask, const T* inp, int64_t n, double p, std::mt19937_64& rng) {
  if (p <= 0) {
    std::copy_n(inp, n, out);
    std::fill_n(mask, n, T(1));
    return;
  }
  std::bernoulli_distribution keep(1.0 - p);
  const T scale = T(1.0 / (1.0 - p));
  for (int64_t i = 0; i < n; ++i) {
    mask[i] = keep(rng) ? scale : T(0);
    out[i] = inp[i] * mask[i];
  }
}

template <typename T>
void dropout_backward(T* dinp, const T* dout, const T* mask, int64_t n) {
  for (int64_t i = 0; i < n; ++i) dinp[i] += dout[i] * mask[i];
}

// log sum_j exp(l[j]), shifted by the maximum.
template <typename T>
T LogSumExp(const T* l, int64_t A) {
  const T mx = *std::max_element(l, l + A);
  T sum = 0;
  for (int64_t j = 0; j < A; ++j) sum += std::exp(l[j] - mx);
  return mx + std::log(sum);
}

template <typename T>
void categorical_forward(T* log_prob, T* entropy, const T* logits, const int32_t* actions,
                         int64_t N, int64_t A) {
  for (int64_t r = 0; r < N; ++r) {
    const T* l = logits + r * A;
    const T lse = LogSumExp(l, A);
    if (log_prob) log_prob[r] = l[actions[r]] - lse;
    if (entropy) {
      T h = 0;
      for (int64_t j = 0; j < A; ++j) {
        const T lp = l[j] - lse;
        h -= std::exp(lp) * lp;
      }
      entropy[r] = h;
    }
  }
}

template <typename T>
void categorical_backward(T* dlogits, const T* dlog_prob, const T* dentropy, const T* logits,
                          const int32_t* actions, int64_t N, int64_t A) {
  for (int64_t r = 0; r < N; ++r) {
    const T* l = logits + r * A;
    const T lse = LogSumExp(l, A);
    T h = 0;
    for (int64_t j = 0; j < A; ++j) h -= std::exp(l[j] - lse) * (l[j] - lse);
    for (int64_t j = 0; j < A; ++j) {
      const T lp = l[j] - lse;
      const T p = std::exp(lp);
      T g = 0;
      if (dlog_prob) g += dlog_prob[r] * ((j == actions[r] ? T(1) : T(0)) - p);
      if (dentropy) g += dentropy[r] * (-p * (lp + h));
      dlogits[r * A + j] += g;
    }
  }
}

#define SRMT_INSTANTIATE(T)                                                                        \
  template void linear_forward<T>(T*, const T*, const T*, const T*, int64_t, int64_t, int64_t);    \
  template void linear_backward<T>(T*, T*, T*, const T*, const T*, const T*, int64_t, int64_t,     \
                                   int64_t);                                                       \
  template void conv1d_forward<T>(T*, const T*, const T*, const T*, int64_t, int64_t, int64_t);    \
  template void conv1d_backward<T>(T*, T*, T*, const T*, const T*, const T*, int64_t, int64_t,     \
                                   int64_t);                                                       \
  template void relu_forward<T>(T*, const T*, int64_t);                                            \
  template void relu_backward<T>(T*, const T*, const T*, int64_t);                                 \
  template void gelu_forward<T>(T*, const T*, int64_t);                                            \
  template void gelu_backward<T>(T*, const T*, const T*, int64_t);                                 \
  template void layernorm_forward<T>(T*, T*, T*, const T*, const T*, const T*, int64_t, int64_t,   \
                                     double);                                                      \
  template void layernorm_backward<T>(T*, T*, T*, const T*, const T*, const T*, const T*,          \
                                      const T*, int64_t, int64_t);                                 \
  template void embedding_forward<T>(T*, const int32_t*, const T*, int64_t, int64_t);              \
  template void embedding_backward<T>(T*, const T*, const int32_t*, int64_t, int64_t);             \
  template void dropout_forward<T>(T*, T*, const T*, int64_t, double, std::mt19937_64&);           \
  template void dropout_backward<T>(T*, const T*, const T*, int64_t);                              \
  template void categorical_forward<T>(T*, T*, const T*, const int32_t*, int64_t, int64_t);        \
  template void categorical_backward<T>(T*, const T*, const T*, const T*, const int32_t*, int64_t, \
                                        int64_t);

SRMT_INSTANTIATE(float)
SRMT_INSTANTIATE(double)
#undef SRMT_INSTANTIATE

}  // namespace srmt::nn
