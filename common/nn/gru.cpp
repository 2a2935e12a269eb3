// gru_cell_forward / gru_cell_backward.
#include "common/nn/gru.hpp"

#include <cmath>

#include "common/nn/layers.hpp"

namespace srmt::nn {
namespace {

template <typename T>
T Sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

}  // namespace

template <typename T>
void gru_cell_forward(T* h_out, T* gi, T* gh, T* r, T* z, T* n, const T* x, const T* h,
                      const T* w_ih, const T* b_ih, const T* w_hh, const T* b_hh, int64_t N,
                      int64_t H) {
  linear_forward(gi, x, w_ih, b_ih, N, H, 3 * H);
  linear_forward(gh, h, w_hh, b_hh, N, H, 3 * H);
  for (int64_t row = 0; row < N; ++row)
    for (int64_t j = 0; j < H; ++j) {
      const T* xi = gi + row * 3 * H;
      const T* hh = gh + row * 3 * H;
      const T rr = Sigmoid(xi[j] + hh[j]);
      const T zz = Sigmoid(xi[H + j] + hh[H + j]);
      const T nn_ = std::tanh(xi[2 * H + j] + rr * hh[2 * H + j]);
      const int64_t k = row * H + j;
      r[k] = rr;
      z[k] = zz;
      n[k] = nn_;
      h_out[k] = (T(1) - zz) * nn_ + zz * h[k];
    }
}

template <typename T>
void gru_cell_backward(T* dx, T* dh, T* dw_ih, T* db_ih, T* dw_hh, T* db_hh, T* dgi, T* dgh,
                       const T* dh_out, const T* gh, const T* r, const T* z, const T* n, const T* x,
                       const T* h, const T* w_ih, const T* w_hh, int64_t N, int64_t H) {
  for (int64_t row = 0; row < N; ++row)
    for (int64_t j = 0; j < H; ++j) {
      const int64_t k = row * H + j;
      const T d = dh_out[k];
      const T zz = z[k], nn_ = n[k], rr = r[k];
      const T ghn = gh[row * 3 * H + 2 * H + j];
      dh[k] += d * zz;
      const T dnp = d * (T(1) - zz) * (T(1) - nn_ * nn_);
      const T dzp = d * (h[k] - nn_) * zz * (T(1) - zz);
      const T drp = dnp * ghn * rr * (T(1) - rr);
      T* dxi = dgi + row * 3 * H;
      T* dhh = dgh + row * 3 * H;
      dxi[j] += drp;
      dhh[j] += drp;
      dxi[H + j] += dzp;
      dhh[H + j] += dzp;
      dxi[2 * H + j] += dnp;
      dhh[2 * H + j] += dnp * rr;
    }
  linear_backward(dx, dw_ih, db_ih, dgi, x, w_ih, N, H, 3 * H);
  linear_backward(dh, dw_hh, db_hh, dgh, h, w_hh, N, H, 3 * H);
}

#define SRMT_INSTANTIATE(T)                                                                        \
  template void gru_cell_forward<T>(T*, T*, T*, T*, T*, T*, const T*, const T*, const T*,          \
                                    const T*, const T*, const T*, int64_t, int64_t);               \
  template void gru_cell_backward<T>(T*, T*, T*, T*, T*, T*, T*, T*, const T*, const T*, const T*, \
                                     const T*, const T*, const T*, const T*, const T*, const T*,   \
                                     int64_t, int64_t);

SRMT_INSTANTIATE(float)
SRMT_INSTANTIATE(double)
#undef SRMT_INSTANTIATE

}  // namespace srmt::nn
