// Attention kernel: per (row, head, query) dot products over head-sized Eigen segments.
#include "common/nn/attention.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/nn/tensor.hpp"

namespace srmt::nn {

template <typename T>
void attention_forward(T* out, T* att, T* drop_mask, const T* q, const T* k, const T* v,
                       const int32_t* kv_set, const int32_t* q_pos, const AttentionShape& s,
                       double dropout_p, std::mt19937_64* rng) {
  const int64_t hs = s.C / s.NH;
  const T scale = T(1) / std::sqrt(T(hs));
  const bool drop = dropout_p > 0 && drop_mask != nullptr;
  if (drop) {
    std::bernoulli_distribution keep(1.0 - dropout_p);
    const T inv = T(1.0 / (1.0 - dropout_p));
    const int64_t n = s.B * s.NH * s.Tq * s.Tk;
    for (int64_t i = 0; i < n; ++i) drop_mask[i] = keep(*rng) ? inv : T(0);
  }
#pragma omp parallel for schedule(static) if (s.B * s.Tq * s.Tk * s.C > 65536)
  for (int64_t b = 0; b < s.B; ++b) {
    const int64_t set = kv_set ? kv_set[b] : b;
    const T* kb = k + set * s.kv_set_stride;
    const T* vb = v + set * s.kv_set_stride;
    for (int64_t h = 0; h < s.NH; ++h) {
      for (int64_t i = 0; i < s.Tq; ++i) {
        const int64_t nk = q_pos ? std::min<int64_t>(q_pos[i] + 1, s.Tk) : s.Tk;
        CMapRow<T> qi(q + b * s.q_row_stride + i * s.q_tok_stride + h * hs, hs);
        T* a = att + ((b * s.NH + h) * s.Tq + i) * s.Tk;
        T mx = -std::numeric_limits<T>::infinity();
        for (int64_t j = 0; j < nk; ++j) {
          a[j] = scale * qi.dot(CMapRow<T>(kb + j * s.kv_tok_stride + h * hs, hs));
          mx = std::max(mx, a[j]);
        }
        T sum = 0;
        for (int64_t j = 0; j < nk; ++j) {
          a[j] = std::exp(a[j] - mx);
          sum += a[j];
        }
        for (int64_t j = 0; j < nk; ++j) a[j] /= sum;
        for (int64_t j = nk; j < s.Tk; ++j) a[j] = 0;
        const T* m = drop ? drop_mask + ((b * s.NH + h) * s.Tq + i) * s.Tk : nullptr;
        MapRow<T> o(out + (b * s.Tq + i) * s.C + h * hs, hs);
        o.setZero();
        for (int64_t j = 0; j < nk; ++j) {
          const T w = m ? a[j] * m[j] : a[j];
          o += w * CMapRow<T>(vb + j * s.kv_tok_stride + h * hs, hs);
        }
      }
    }
  }
}

template <typename T>
void attention_backward(T* dq, T* dk, T* dv, const T* dout, const T* att, const T* drop_mask,
                        const T* q, const T* k, const T* v, const int32_t* kv_set,
                        const int32_t* q_pos, const AttentionShape& s) {
  const int64_t hs = s.C / s.NH;
  const T scale = T(1) / std::sqrt(T(hs));
  // Heads touch disjoint columns of dq, dk and dv, so threads split heads; rows sharing a
  // key set stay within one thread.
#pragma omp parallel if (s.B * s.Tq * s.Tk * s.C > 65536)
  {
    std::vector<T> da(s.Tk);
#pragma omp for schedule(static)
    for (int64_t h = 0; h < s.NH; ++h) {
      for (int64_t b = 0; b < s.B; ++b) {
        const int64_t set = kv_set ? kv_set[b] : b;
        const int64_t kv_off = set * s.kv_set_stride + h * hs;
        for (int64_t i = 0; i < s.Tq; ++i) {
          const int64_t nk = q_pos ? std::min<int64_t>(q_pos[i] + 1, s.Tk) : s.Tk;
          const int64_t a_off = ((b * s.NH + h) * s.Tq + i) * s.Tk;
          const T* a = att + a_off;
          const T* m = drop_mask ? drop_mask + a_off : nullptr;
          CMapRow<T> go(dout + (b * s.Tq + i) * s.C + h * hs, hs);
          const int64_t q_off = b * s.q_row_stride + i * s.q_tok_stride + h * hs;
          // d(att after dropout) = go . v_j; dv_j += att_d * go
          T dot = 0;
          for (int64_t j = 0; j < nk; ++j) {
            const T mj = m ? m[j] : T(1);
            const int64_t kj = kv_off + j * s.kv_tok_stride;
            da[j] = go.dot(CMapRow<T>(v + kj, hs)) * mj;
            if (dv) MapRow<T>(dv + kj, hs) += (a[j] * mj) * go;
            dot += a[j] * da[j];
          }
          for (int64_t j = 0; j < nk; ++j) {
            const T ds = a[j] * (da[j] - dot) * scale;
            const int64_t kj = kv_off + j * s.kv_tok_stride;
            if (dq) MapRow<T>(dq + q_off, hs) += ds * CMapRow<T>(k + kj, hs);
            if (dk) MapRow<T>(dk + kj, hs) += ds * CMapRow<T>(q + q_off, hs);
          }
        }
      }
    }
  }
}

#define SRMT_INSTANTIATE(T)                                                                    \
  template void attention_forward<T>(T*, T*, T*, const T*, const T*, const T*, const int32_t*, \
                                     const int32_t*, const AttentionShape&, double,            \
                                     std::mt19937_64*);                                        \
  template void attention_backward<T>(T*, T*, T*, const T*, const T*, const T*, const T*,      \
                                      const T*, const T*, const int32_t*, const int32_t*,      \
                                      const AttentionShape&);

SRMT_INSTANTIATE(float)
SRMT_INSTANTIATE(double)
#undef SRMT_INSTANTIATE

}  // namespace srmt::nn
