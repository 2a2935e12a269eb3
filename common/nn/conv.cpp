// conv3x3 by im2col (columns ordered (ky,kx,c), so each tap copies C contiguous values) and by
// Winograd F(2x2,3x3) (conv.hpp). Winograd's transforms, with d a 4x4 input tile, g a 3x3
// filter and m the 4x4 product in the transform domain:
//   V = Bt d Bt',  U = G g G',  Y = At m At'  (Y the 2x2 outputs), with
//   Bt = [1 0 -1 0; 0 1 1 0; 0 -1 1 0; 0 1 0 -1], G = [1 0 0; .5 .5 .5; .5 -.5 .5; 0 0 1],
//   At = [1 1 1 0; 0 1 -1 -1];
// backward: dm = At' dY At, dd = Bt' dV Bt (scattered back over the overlapping tiles),
// dg = G' dU G. The transforms are additions and exact halvings, vectorised over channels.
#include "common/nn/conv.hpp"

#include <algorithm>
#include <cstring>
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
  thread_local std::vector<T> buffers[12];
  return buffers[which];
}

template <typename T>
void im2col_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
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
void im2col_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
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

// ---- Winograd F(2x2,3x3)

// Tiles per block: a block's 16 transform-domain products are (tiles x C) * (C x OC). About
// 128 keeps a block's transformed inputs and products (2 x 16 x tiles x C values, 1 MiB at
// C = 64) in L2: measured by bench_conv at 11x11, C = 64 (64 to 192 within 5%; 1024 was 1.3x
// slower).
constexpr int64_t kWinoBlockTiles = 128;

// 512-bit vectors of GCC's vector extension (explicit, so not subject to the build's
// -mprefer-vector-width=256, which only limits the auto-vectoriser): 2x the 256-bit rate on
// this CPU (bench_conv: 2.2x over im2col with them, 1.4x with 256-bit ones). Without AVX-512 GCC
// splits them into the widest vectors the target has.
template <typename T>
struct Simd;
template <>
struct Simd<float> {
  typedef float V __attribute__((vector_size(64)));
  static constexpr int kLanes = 16;
};
template <>
struct Simd<double> {
  typedef double V __attribute__((vector_size(64)));
  static constexpr int kLanes = 8;
};

// Channel counts rounded up to whole vectors: the transform-domain matrices' row length.
template <typename T>
int64_t Padded(int64_t n) {
  constexpr int64_t L = Simd<T>::kLanes;
  return (n + L - 1) / L * L;
}

// The transform domain's products, c[r][j] (+)= sum_k a(r,k) b[k][j] for r < R, j < NV
// vectors, a(r,k) = a[r*ar + k*ak]. Every output is one chain of multiply-adds in k order
// whatever its row's place in a block, so a row's result does not depend on the other rows (a
// decentralised agent's one image gets the bits that image gets in a batch; Eigen's GEMM sums
// a block's last rows in another order).
template <typename T, int R, int NV>
void gemm_tile(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
               int64_t K, bool accumulate) {
  using V = typename Simd<T>::V;
  constexpr int L = Simd<T>::kLanes;
  V s[R][NV];
  for (int r = 0; r < R; ++r)
    for (int j = 0; j < NV; ++j) {
      if (accumulate)
        std::memcpy(&s[r][j], c + r * ldc + j * L, sizeof(V));
      else
        s[r][j] = V{};
    }
  for (int64_t k = 0; k < K; ++k) {
    V bv[NV];
    for (int j = 0; j < NV; ++j) std::memcpy(&bv[j], b + k * ldb + j * L, sizeof(V));
    for (int r = 0; r < R; ++r) {
      const T av = a[r * ar + k * ak];
      for (int j = 0; j < NV; ++j) s[r][j] += av * bv[j];
    }
  }
  for (int r = 0; r < R; ++r)
    for (int j = 0; j < NV; ++j) std::memcpy(c + r * ldc + j * L, &s[r][j], sizeof(V));
}

template <typename T, int R>
void gemm_rows(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
               int64_t K, int64_t cols, bool acc) {
  constexpr int64_t L = Simd<T>::kLanes;
  int64_t j = 0;
  for (; j + 4 * L <= cols; j += 4 * L)
    gemm_tile<T, R, 4>(c + j, ldc, a, ar, ak, b + j, ldb, K, acc);
  switch ((cols - j) / L) {
    case 3:
      gemm_tile<T, R, 3>(c + j, ldc, a, ar, ak, b + j, ldb, K, acc);
      break;
    case 2:
      gemm_tile<T, R, 2>(c + j, ldc, a, ar, ak, b + j, ldb, K, acc);
      break;
    case 1:
      gemm_tile<T, R, 1>(c + j, ldc, a, ar, ak, b + j, ldb, K, acc);
      break;
    default:
      break;
  }
}

// c (rows x cols, row stride ldc) (+)= a (rows x K) * b (K x cols); cols a whole number of
// vectors.
template <typename T>
void wino_gemm(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
               int64_t rows, int64_t K, int64_t cols, bool acc) {
  constexpr int64_t R = 6;
  int64_t r = 0;
  for (; r + R <= rows; r += R)
    gemm_rows<T, R>(c + r * ldc, ldc, a + r * ar, ar, ak, b, ldb, K, cols, acc);
  T* cr = c + r * ldc;
  const T* arow = a + r * ar;
  switch (rows - r) {
    case 5:
      gemm_rows<T, 5>(cr, ldc, arow, ar, ak, b, ldb, K, cols, acc);
      break;
    case 4:
      gemm_rows<T, 4>(cr, ldc, arow, ar, ak, b, ldb, K, cols, acc);
      break;
    case 3:
      gemm_rows<T, 3>(cr, ldc, arow, ar, ak, b, ldb, K, cols, acc);
      break;
    case 2:
      gemm_rows<T, 2>(cr, ldc, arow, ar, ak, b, ldb, K, cols, acc);
      break;
    case 1:
      gemm_rows<T, 1>(cr, ldc, arow, ar, ak, b, ldb, K, cols, acc);
      break;
    default:
      break;
  }
}

// The filters in the transform domain, (G g G')[xi] for g = weight[oc][c], stored at
// U[xi * plane + c * sc + oc * so]: U[xi] as (C x ld) with (sc, so) = (ld, 1), or its transpose.
template <typename T>
void wino_weights(T* U, int64_t plane, int64_t sc, int64_t so, const T* weight, int64_t C,
                  int64_t OC) {
  for (int64_t o = 0; o < OC; ++o)
    for (int64_t c = 0; c < C; ++c) {
      const T* g = weight + (o * C + c) * 9;
      T s[4][3];
      for (int j = 0; j < 3; ++j) {
        s[0][j] = g[j];
        s[1][j] = (g[j] + g[3 + j] + g[6 + j]) * T(0.5);
        s[2][j] = (g[j] - g[3 + j] + g[6 + j]) * T(0.5);
        s[3][j] = g[6 + j];
      }
      for (int i = 0; i < 4; ++i) {
        const T u[4] = {s[i][0], (s[i][0] + s[i][1] + s[i][2]) * T(0.5),
                        (s[i][0] - s[i][1] + s[i][2]) * T(0.5), s[i][2]};
        for (int j = 0; j < 4; ++j) U[(i * 4 + j) * plane + c * sc + o * so] = u[j];
      }
    }
}

// dweight[oc][c] += G' dU G, dU[xi] as (C x ld).
template <typename T>
void wino_weights_backward(T* dweight, const T* dU, int64_t ld, int64_t C, int64_t OC) {
  const int64_t plane = C * ld;
  for (int64_t o = 0; o < OC; ++o)
    for (int64_t c = 0; c < C; ++c) {
      T d[4][4], r[3][4];
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) d[i][j] = dU[(i * 4 + j) * plane + c * ld + o];
      for (int j = 0; j < 4; ++j) {
        r[0][j] = d[0][j] + (d[1][j] + d[2][j]) * T(0.5);
        r[1][j] = (d[1][j] - d[2][j]) * T(0.5);
        r[2][j] = (d[1][j] + d[2][j]) * T(0.5) + d[3][j];
      }
      T* g = dweight + (o * C + c) * 9;
      for (int i = 0; i < 3; ++i) {
        g[i * 3 + 0] += r[i][0] + (r[i][1] + r[i][2]) * T(0.5);
        g[i * 3 + 1] += (r[i][1] - r[i][2]) * T(0.5);
        g[i * 3 + 2] += (r[i][1] + r[i][2]) * T(0.5) + r[i][3];
      }
    }
}

// A block of images and its tiles: tiles down and across (ceil(H/2), ceil(W/2)), tile t of the
// block image-major, then row, then column; each transform-domain matrix is (nt x ld).
struct WinoBlock {
  int64_t b0, nb, H, W, th, tw, nt, ld;
  int64_t plane() const { return nt * ld; }
};

// V[xi][t][c] = (Bt d Bt')[xi]; pixels outside the image read `zeros` (C zeros).
template <typename T>
void wino_input(T* V, const T* inp, const WinoBlock& k, int64_t C, const T* zeros) {
  const int64_t plane = k.plane();
  int64_t t = 0;
  for (int64_t b = 0; b < k.nb; ++b) {
    const T* img = inp + (k.b0 + b) * k.H * k.W * C;
    for (int64_t ty = 0; ty < k.th; ++ty)
      for (int64_t tx = 0; tx < k.tw; ++tx, ++t) {
        const T* px[4][4];
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) {
            const int64_t y = 2 * ty - 1 + i, x = 2 * tx - 1 + j;
            px[i][j] = (y >= 0 && y < k.H && x >= 0 && x < k.W) ? img + (y * k.W + x) * C : zeros;
          }
        T* v = V + t * k.ld;
#pragma GCC ivdep
        for (int64_t c = 0; c < C; ++c) {
          T r[4][4];
          for (int j = 0; j < 4; ++j) {
            r[0][j] = px[0][j][c] - px[2][j][c];
            r[1][j] = px[1][j][c] + px[2][j][c];
            r[2][j] = px[2][j][c] - px[1][j][c];
            r[3][j] = px[1][j][c] - px[3][j][c];
          }
          for (int i = 0; i < 4; ++i) {
            v[(i * 4 + 0) * plane + c] = r[i][0] - r[i][2];
            v[(i * 4 + 1) * plane + c] = r[i][1] + r[i][2];
            v[(i * 4 + 2) * plane + c] = r[i][2] - r[i][1];
            v[(i * 4 + 3) * plane + c] = r[i][1] - r[i][3];
          }
        }
      }
  }
}

// dinp += Bt' dV Bt, tile by tile in order (tiles overlap by two pixels); pixels outside the
// image go to `sink` (16*C scratch).
template <typename T>
void wino_input_backward(T* dinp, const T* dV, const WinoBlock& k, int64_t C, T* sink) {
  const int64_t plane = k.plane();
  int64_t t = 0;
  for (int64_t b = 0; b < k.nb; ++b) {
    T* img = dinp + (k.b0 + b) * k.H * k.W * C;
    for (int64_t ty = 0; ty < k.th; ++ty)
      for (int64_t tx = 0; tx < k.tw; ++tx, ++t) {
        T* px[4][4];
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) {
            const int64_t y = 2 * ty - 1 + i, x = 2 * tx - 1 + j;
            px[i][j] = (y >= 0 && y < k.H && x >= 0 && x < k.W) ? img + (y * k.W + x) * C
                                                                : sink + (i * 4 + j) * C;
          }
        const T* v = dV + t * k.ld;
#pragma GCC ivdep
        for (int64_t c = 0; c < C; ++c) {
          T r[4][4];
          for (int j = 0; j < 4; ++j) {
            const T v0 = v[(0 * 4 + j) * plane + c], v1 = v[(1 * 4 + j) * plane + c];
            const T v2 = v[(2 * 4 + j) * plane + c], v3 = v[(3 * 4 + j) * plane + c];
            r[0][j] = v0;
            r[1][j] = v1 - v2 + v3;
            r[2][j] = v1 + v2 - v0;
            r[3][j] = -v3;
          }
          for (int i = 0; i < 4; ++i) {
            px[i][0][c] += r[i][0];
            px[i][1][c] += r[i][1] - r[i][2] + r[i][3];
            px[i][2][c] += r[i][1] + r[i][2] - r[i][0];
            px[i][3][c] -= r[i][3];
          }
        }
      }
  }
}

// out = At m At' + bias; outputs outside the image go to `sink` (4*OC scratch).
template <typename T>
void wino_output(T* out, const T* M, const T* bias, const WinoBlock& k, int64_t OC, T* sink) {
  const int64_t plane = k.plane();
  int64_t t = 0;
  for (int64_t b = 0; b < k.nb; ++b) {
    T* img = out + (k.b0 + b) * k.H * k.W * OC;
    for (int64_t ty = 0; ty < k.th; ++ty)
      for (int64_t tx = 0; tx < k.tw; ++tx, ++t) {
        T* py[2][2];
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) {
            const int64_t y = 2 * ty + i, x = 2 * tx + j;
            py[i][j] = (y < k.H && x < k.W) ? img + (y * k.W + x) * OC : sink + (i * 2 + j) * OC;
          }
        const T* m = M + t * k.ld;
#pragma GCC ivdep
        for (int64_t c = 0; c < OC; ++c) {
          T s[2][4];
          for (int j = 0; j < 4; ++j) {
            const T m0 = m[(0 * 4 + j) * plane + c], m1 = m[(1 * 4 + j) * plane + c];
            const T m2 = m[(2 * 4 + j) * plane + c], m3 = m[(3 * 4 + j) * plane + c];
            s[0][j] = m0 + m1 + m2;
            s[1][j] = m1 - m2 - m3;
          }
          for (int i = 0; i < 2; ++i) {
            py[i][0][c] = s[i][0] + s[i][1] + s[i][2] + bias[c];
            py[i][1][c] = s[i][1] - s[i][2] - s[i][3] + bias[c];
          }
        }
      }
  }
}

// dM[xi][t][oc] = (At' dY At)[xi]; outputs outside the image read `zeros` (OC zeros).
template <typename T>
void wino_output_backward(T* dM, const T* dout, const WinoBlock& k, int64_t OC, const T* zeros) {
  const int64_t plane = k.plane();
  int64_t t = 0;
  for (int64_t b = 0; b < k.nb; ++b) {
    const T* img = dout + (k.b0 + b) * k.H * k.W * OC;
    for (int64_t ty = 0; ty < k.th; ++ty)
      for (int64_t tx = 0; tx < k.tw; ++tx, ++t) {
        const T* py[2][2];
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) {
            const int64_t y = 2 * ty + i, x = 2 * tx + j;
            py[i][j] = (y < k.H && x < k.W) ? img + (y * k.W + x) * OC : zeros;
          }
        T* m = dM + t * k.ld;
#pragma GCC ivdep
        for (int64_t c = 0; c < OC; ++c) {
          T r[4][2];
          for (int j = 0; j < 2; ++j) {
            const T d0 = py[0][j][c], d1 = py[1][j][c];
            r[0][j] = d0;
            r[1][j] = d0 + d1;
            r[2][j] = d0 - d1;
            r[3][j] = -d1;
          }
          for (int i = 0; i < 4; ++i) {
            m[(i * 4 + 0) * plane + c] = r[i][0];
            m[(i * 4 + 1) * plane + c] = r[i][0] + r[i][1];
            m[(i * 4 + 2) * plane + c] = r[i][0] - r[i][1];
            m[(i * 4 + 3) * plane + c] = -r[i][1];
          }
        }
      }
  }
}

// Images per block, and the block starting at image b0.
WinoBlock MakeBlock(int64_t b0, int64_t B, int64_t H, int64_t W, int64_t ld) {
  const int64_t th = (H + 1) / 2, tw = (W + 1) / 2;
  const int64_t imgs = std::max<int64_t>(1, kWinoBlockTiles / (th * tw));
  const int64_t nb = std::min(imgs, B - b0);
  return WinoBlock{b0, nb, H, W, th, tw, nb * th * tw, ld};
}

template <typename T>
void winograd_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
                      int64_t W, int64_t C, int64_t OC) {
  const int64_t OCp = Padded<T>(OC);
  const WinoBlock first = MakeBlock(0, B, H, W, OCp);
  std::vector<T>& U = scratch<T>(5);  // U[xi]: (C x OCp)
  U.assign(16 * C * OCp, T(0));
  wino_weights(U.data(), C * OCp, OCp, 1, weight, C, OC);
  std::vector<T>& V = scratch<T>(6);  // V[xi]: (nt x C)
  std::vector<T>& M = scratch<T>(7);  // M[xi]: (nt x OCp)
  V.resize(16 * first.nt * C);
  M.resize(16 * first.nt * OCp);
  std::vector<T>& zeros = scratch<T>(8);
  zeros.assign(std::max(C, OC), T(0));
  std::vector<T>& sink = scratch<T>(9);
  sink.resize(16 * std::max(C, OC));
  for (int64_t b0 = 0; b0 < B; b0 += first.nb) {
    WinoBlock k = MakeBlock(b0, B, H, W, C);
    wino_input(V.data(), inp, k, C, zeros.data());
    for (int xi = 0; xi < 16; ++xi)
      wino_gemm(M.data() + xi * k.nt * OCp, OCp, V.data() + xi * k.nt * C, C, 1,
                U.data() + xi * C * OCp, OCp, k.nt, C, OCp, false);
    k.ld = OCp;
    wino_output(out, M.data(), bias ? bias : zeros.data(), k, OC, sink.data());
  }
}

template <typename T>
void winograd_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                       int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC) {
  const int64_t Cp = Padded<T>(C), OCp = Padded<T>(OC), HW = H * W;
  const WinoBlock first = MakeBlock(0, B, H, W, OCp);
  std::vector<T>& UT = scratch<T>(5);  // U[xi] transposed: (OC x Cp)
  if (dinp) {
    UT.assign(16 * OC * Cp, T(0));
    wino_weights(UT.data(), OC * Cp, 1, Cp, weight, C, OC);
  }
  std::vector<T>& dU = scratch<T>(10);  // dU[xi]: (C x OCp)
  if (dweight) dU.assign(16 * C * OCp, T(0));
  std::vector<T>& V = scratch<T>(6);    // V[xi]: (nt x C)
  std::vector<T>& dM = scratch<T>(7);   // dM[xi]: (nt x OCp)
  std::vector<T>& dV = scratch<T>(11);  // dV[xi]: (nt x Cp)
  V.resize(16 * first.nt * C);
  dM.resize(16 * first.nt * OCp);
  dV.resize(16 * first.nt * Cp);
  std::vector<T>& zeros = scratch<T>(8);
  zeros.assign(std::max(C, OC), T(0));
  std::vector<T>& sink = scratch<T>(9);
  sink.resize(16 * std::max(C, OC));
  for (int64_t b0 = 0; b0 < B; b0 += first.nb) {
    WinoBlock k = MakeBlock(b0, B, H, W, OCp);
    const int64_t nt = k.nt;
    wino_output_backward(dM.data(), dout, k, OC, zeros.data());
    if (dweight) {
      k.ld = C;
      wino_input(V.data(), inp, k, C, zeros.data());
      // dU[xi] += V[xi]' dM[xi]: rows c, depth the block's tiles.
      for (int xi = 0; xi < 16; ++xi)
        wino_gemm(dU.data() + xi * C * OCp, OCp, V.data() + xi * nt * C, 1, C,
                  dM.data() + xi * nt * OCp, OCp, C, nt, OCp, true);
    }
    if (dbias) add_column_sums(dbias, dout + b0 * HW * OC, k.nb * HW, OC);
    if (dinp) {
      for (int xi = 0; xi < 16; ++xi)
        wino_gemm(dV.data() + xi * nt * Cp, Cp, dM.data() + xi * nt * OCp, OCp, 1,
                  UT.data() + xi * OC * Cp, Cp, nt, OC, Cp, false);
      k.ld = Cp;
      wino_input_backward(dinp, dV.data(), k, C, sink.data());
    }
  }
  if (dweight) wino_weights_backward(dweight, dU.data(), OCp, C, OC);
}

}  // namespace

ConvAlgo ResolveConvAlgo(ConvAlgo algo, int64_t C, int64_t OC) {
  if (algo != ConvAlgo::kAuto) return algo;
  return C >= 8 && OC >= 8 ? ConvAlgo::kWinograd : ConvAlgo::kIm2col;
}

template <typename T>
void conv3x3_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
                     int64_t W, int64_t C, int64_t OC, ConvAlgo algo) {
  if (ResolveConvAlgo(algo, C, OC) == ConvAlgo::kWinograd)
    winograd_forward(out, inp, weight, bias, B, H, W, C, OC);
  else
    im2col_forward(out, inp, weight, bias, B, H, W, C, OC);
}

template <typename T>
void conv3x3_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                      int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC, ConvAlgo algo) {
  if (ResolveConvAlgo(algo, C, OC) == ConvAlgo::kWinograd)
    winograd_backward(dinp, dweight, dbias, dout, inp, weight, B, H, W, C, OC);
  else
    im2col_backward(dinp, dweight, dbias, dout, inp, weight, B, H, W, C, OC);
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
                                   int64_t, int64_t, ConvAlgo);                                   \
  template void conv3x3_backward<T>(T*, T*, T*, const T*, const T*, const T*, int64_t, int64_t,   \
                                    int64_t, int64_t, int64_t, ConvAlgo);                         \
  template void conv3x3_reference<T>(T*, const T*, const T*, const T*, int64_t, int64_t, int64_t, \
                                     int64_t, int64_t);                                           \
  template void nchw_to_nhwc<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);                \
  template void nhwc_to_nchw<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);                \
  template void nhwc_to_nchw_backward<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);

SRMT_INSTANTIATE(float)
SRMT_INSTANTIATE(double)
#undef SRMT_INSTANTIATE

}  // namespace srmt::nn
