// im2col lowering of conv3x3: columns ordered (ky,kx,c) so each tap copies C contiguous values.
#include "common/nn/conv.hpp"

#include <algorithm>
#include <vector>

#include "common/nn/tensor.hpp"

namespace srmt::nn {

namespace {

// Rows of the column matrix per GEMM: big enough for GEMM efficiency, small enough for cache.
constexpr int64_t kBlockRows = 4096;

// Weight (OC,C,3,3) -> (OC, 9C) with columns (ky,kx,c).
template <typename T>
void permute_weight(T* wp, const T* w, int64_t C, int64_t OC) {
  for (int64_t o = 0; o < OC; ++o)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t k = 0; k < 9; ++k) wp[o * 9 * C + k * C + c] = w[(o * C + c) * 9 + k];
}

template <typename T>
void im2col(T* col, const T* inp, int64_t b0, int64_t nb, int64_t H, int64_t W, int64_t C) {
  const int64_t K = 9 * C;
  for (int64_t b = 0; b < nb; ++b) {
    const T* img = inp + (b0 + b) * H * W * C;
    for (int64_t y = 0; y < H; ++y)
      for (int64_t x = 0; x < W; ++x) {
        T* row = col + ((b * H + y) * W + x) * K;
        for (int64_t ky = 0; ky < 3; ++ky) {
          const int64_t yy = y + ky - 1;
          for (int64_t kx = 0; kx < 3; ++kx) {
            const int64_t xx = x + kx - 1;
            T* dst = row + (ky * 3 + kx) * C;
            if (yy < 0 || yy >= H || xx < 0 || xx >= W)
              std::fill_n(dst, C, T(0));
            else
              std::copy_n(img + (yy * W + xx) * C, C, dst);
          }
        }
      }
  }
}

template <typename T>
std::vector<T>& scratch(int which) {
  thread_local std::vector<T> buffers[5];
  return buffers[which];
}

}  // namespace

template <typename T>
void conv3x3_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
                     int64_t W, int64_t C, int64_t OC) {
  const int64_t K = 9 * C, HW = H * W;
  std::vector<T>& wp = scratch<T>(0);
  wp.resize(OC * K);
  permute_weight(wp.data(), weight, C, OC);
  const int64_t imgs = std::max<int64_t>(1, kBlockRows / HW);
  std::vector<T>& col = scratch<T>(1);
  col.resize(std::min(imgs, B) * HW * K);
  CMapMat<T> wm(wp.data(), OC, K);
  for (int64_t b0 = 0; b0 < B; b0 += imgs) {
    const int64_t nb = std::min(imgs, B - b0);
    im2col(col.data(), inp, b0, nb, H, W, C);
    MapMat<T> o(out + b0 * HW * OC, nb * HW, OC);
    o.noalias() = CMapMat<T>(col.data(), nb * HW, K) * wm.transpose();
    if (bias) o.rowwise() += CMapRow<T>(bias, OC);
  }
}

template <typename T>
void conv3x3_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                      int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC) {
  const int64_t K = 9 * C, HW = H * W;
  std::vector<T>& dwp_buf = scratch<T>(3);
  dwp_buf.assign(OC * K, T(0));
  MapMat<T> dwp(dwp_buf.data(), OC, K);
  const int64_t imgs = std::max<int64_t>(1, kBlockRows / HW);
  std::vector<T>& col = scratch<T>(1);
  std::vector<T>& dcol = scratch<T>(2);
  col.resize(std::min(imgs, B) * HW * K);
  dcol.resize(std::min(imgs, B) * HW * 9 * OC);
  // Flipped, transposed filter (C, 9*OC): wf[c][(ky,kx,o)] = w[o][c][2-ky][2-kx].
  std::vector<T>& wf_buf = scratch<T>(4);
  if (dinp) {
    wf_buf.resize(C * 9 * OC);
    for (int64_t o = 0; o < OC; ++o)
      for (int64_t c = 0; c < C; ++c)
        for (int64_t k = 0; k < 9; ++k)
          wf_buf[c * 9 * OC + (8 - k) * OC + o] = weight[(o * C + c) * 9 + k];
  }
  CMapMat<T> wf(wf_buf.data(), C, 9 * OC);
  for (int64_t b0 = 0; b0 < B; b0 += imgs) {
    const int64_t nb = std::min(imgs, B - b0);
    CMapMat<T> g(dout + b0 * HW * OC, nb * HW, OC);
    if (dweight) {
      im2col(col.data(), inp, b0, nb, H, W, C);
      dwp.noalias() += g.transpose() * CMapMat<T>(col.data(), nb * HW, K);
    }
    if (dbias) add_column_sums(dbias, dout + b0 * HW * OC, nb * HW, OC);
    if (dinp) {
      // dinp is dout convolved with the flipped, transposed filter: one more im2col GEMM of
      // depth 9*OC (GEMM-friendly), instead of a depth-OC GEMM and a 9x scatter-add.
      im2col(dcol.data(), dout, b0, nb, H, W, OC);
      MapMat<T>(dinp + b0 * HW * C, nb * HW, C).noalias() +=
          CMapMat<T>(dcol.data(), nb * HW, 9 * OC) * wf.transpose();
    }
  }
  if (dweight)
    for (int64_t o = 0; o < OC; ++o)
      for (int64_t c = 0; c < C; ++c)
        for (int64_t k = 0; k < 9; ++k) dweight[(o * C + c) * 9 + k] += dwp(o, k * C + c);
}

template <typename T>
void conv3x3_reference(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
                       int64_t W, int64_t C, int64_t OC) {
  for (int64_t b = 0; b < B; ++b)
    for (int64_t o = 0; o < OC; ++o)
      for (int64_t y = 0; y < H; ++y)
        for (int64_t x = 0; x < W; ++x) {
          T s = bias ? bias[o] : T(0);
          for (int64_t c = 0; c < C; ++c)
            for (int64_t ky = 0; ky < 3; ++ky)
              for (int64_t kx = 0; kx < 3; ++kx) {
                const int64_t yy = y + ky - 1, xx = x + kx - 1;
                if (yy < 0 || yy >= H || xx < 0 || xx >= W) continue;
                s += weight[((o * C + c) * 3 + ky) * 3 + kx] * inp[((b * C + c) * H + yy) * W + xx];
              }
          out[((b * OC + o) * H + y) * W + x] = s;
        }
}

template <typename T>
void nchw_to_nhwc(T* out, const T* inp, int64_t B, int64_t C, int64_t H, int64_t W) {
  for (int64_t b = 0; b < B; ++b)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t p = 0; p < H * W; ++p)
        out[(b * H * W + p) * C + c] = inp[(b * C + c) * H * W + p];
}

template <typename T>
void nhwc_to_nchw(T* out, const T* inp, int64_t B, int64_t C, int64_t H, int64_t W) {
  for (int64_t b = 0; b < B; ++b)
    for (int64_t p = 0; p < H * W; ++p)
      for (int64_t c = 0; c < C; ++c) out[(b * C + c) * H * W + p] = inp[(b * H * W + p) * C + c];
}

template <typename T>
void nhwc_to_nchw_backward(T* dinp, const T* dout, int64_t B, int64_t C, int64_t H, int64_t W) {
  for (int64_t b = 0; b < B; ++b)
    for (int64_t p = 0; p < H * W; ++p)
      for (int64_t c = 0; c < C; ++c)
        dinp[(b * H * W + p) * C + c] += dout[(b * C + c) * H * W + p];
}

#define SRMT_INSTANTIATE(T)                                                                       \
  template void conv3x3_forward<T>(T*, const T*, const T*, const T*, int64_t, int64_t, int64_t,   \
                                   int64_t, int64_t);                                             \
  template void conv3x3_backward<T>(T*, T*, T*, const T*, const T*, const T*, int64_t, int64_t,   \
                                    int64_t, int64_t, int64_t);                                   \
  template void conv3x3_reference<T>(T*, const T*, const T*, const T*, int64_t, int64_t, int64_t, \
                                     int64_t, int64_t);                                           \
  template void nchw_to_nhwc<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);                \
  template void nhwc_to_nchw<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);                \
  template void nhwc_to_nchw_backward<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);

SRMT_INSTANTIATE(float)
SRMT_INSTANTIATE(double)
#undef SRMT_INSTANTIATE

}  // namespace srmt::nn
