// conv3x3 by im2col (columns ordered (ky,kx,c), so each tap copies C contiguous values) and by
// Winograd F(2x2,3x3) (conv.hpp). Winograd's transforms, with d a 4x4 input tile, g a 3x3
// filter and m the 4x4 product in the transform domain:
//   V = Bt d Bt',  U = G g G',  Y = At m At'  (Y the 2x2 outputs), with
//   Bt = [1 0 -1 0; 0 1 1 0; 0 -1 1 0; 0 1 0 -1], G = [1 0 0; .5 .5 .5; .5 -.5 .5; 0 0 1],
//   At = [1 1 1 0; 0 1 -1 -1];
// backward: dm = At' dY At, dd = Bt' dV Bt (scattered back over the overlapping tiles),
// dg = G' dU G. The transforms are additions and exact halvings, vectorised over channels.
#include "common/nn/conv.hpp"

#if defined(__AVX512BF16__) && defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstring>
#include <type_traits>
#include <vector>

#include "common/nn/gemm.hpp"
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

// Channel counts rounded up to whole vectors: the transform-domain matrices' row length.
template <typename T>
int64_t Padded(int64_t n) {
  constexpr int64_t L = kGemmLanes<T>;
  return (n + L - 1) / L * L;
}

// ---- bf16 products (AVX-512 BF16 where the CPU has it)

// fp32 -> bf16, rounded to nearest even (NaNs stay NaNs).
inline uint16_t ToBf16(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  if ((u & 0x7fffffffu) > 0x7f800000u) return uint16_t((u >> 16) | 0x40u);
  return uint16_t((u + 0x7fffu + ((u >> 16) & 1u)) >> 16);
}

template <typename O, typename T>
O Store(T x) {
  if constexpr (std::is_same_v<O, uint16_t>)
    return ToBf16(float(x));
  else
    return x;
}

// Pairs of bf16 in one 32-bit word, the even-indexed element in the low half: the operand
// layout of vdpbf16ps, which adds a.lo*b.lo + a.hi*b.hi to an fp32 lane.
inline uint32_t Pair(float even, float odd) {
  return uint32_t(ToBf16(even)) | (uint32_t(ToBf16(odd)) << 16);
}

// o[0..n) = bf16 of a[0..n): 16 at a time by vcvtneps2bf16 where the CPU has it (round to
// nearest even, as ToBf16, which converts the rest).
inline void ToBf16Row(uint16_t* o, const float* a, int64_t n) {
  int64_t j = 0;
#if defined(__AVX512BF16__) && defined(__AVX512F__)
  for (; j + 16 <= n; j += 16)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + j),
                        (__m256i)_mm512_cvtneps_pbh(_mm512_loadu_ps(a + j)));
#endif
  for (; j < n; ++j) o[j] = ToBf16(a[j]);
}

// o[j] = Pair(even[j], odd[j]) (odd == nullptr: zeros) for j < n.
inline void PairRow(uint32_t* o, const float* even, const float* odd, int64_t n) {
  int64_t j = 0;
#if defined(__AVX512BF16__) && defined(__AVX512F__)
  const __m512i interleave =
      _mm512_set_epi16(31, 15, 30, 14, 29, 13, 28, 12, 27, 11, 26, 10, 25, 9, 24, 8, 23, 7, 22, 6,
                       21, 5, 20, 4, 19, 3, 18, 2, 17, 1, 16, 0);
  for (; j + 16 <= n; j += 16) {
    const __m512 e = _mm512_loadu_ps(even + j);
    const __m512 od = odd ? _mm512_loadu_ps(odd + j) : _mm512_setzero_ps();
    const __m512i both = (__m512i)_mm512_cvtne2ps_pbh(od, e);  // e in the low half
    _mm512_storeu_si512(o + j, _mm512_permutexvar_epi16(interleave, both));
  }
#endif
  for (; j < n; ++j) o[j] = Pair(even[j], odd ? odd[j] : 0.f);
}

// b (planes of K x cols, fp32, row stride ld) -> pairs along k, (ceil(K/2) x cols) per plane;
// an odd K's last pair holds a zero.
void PackPairs(std::vector<uint32_t>& out, const float* b, int64_t planes, int64_t K, int64_t ld,
               int64_t cols) {
  const int64_t KP = (K + 1) / 2;
  out.resize(planes * KP * cols);
  for (int64_t p = 0; p < planes; ++p)
    for (int64_t kp = 0; kp < KP; ++kp) {
      const float* even = b + (p * K + 2 * kp) * ld;
      const float* odd = 2 * kp + 1 < K ? even + ld : nullptr;
      PairRow(out.data() + (p * KP + kp) * cols, even, odd, cols);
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

// V[xi][t][c] = (Bt d Bt')[xi], stored as O (T, or bf16 rounded to nearest even, its
// columns C..ld zeroed); pixels outside the image read `zeros` (C zeros).
template <typename T, typename O>
void wino_input(O* V, const T* inp, const WinoBlock& k, int64_t C, const T* zeros) {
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
        O* v = V + t * k.ld;
        int64_t c = 0;
#if defined(__AVX512F__)
#if defined(__AVX512BF16__)
        constexpr bool kVector =
            std::is_same_v<T, float> && (std::is_same_v<O, float> || std::is_same_v<O, uint16_t>);
#else
        constexpr bool kVector = std::is_same_v<T, float> && std::is_same_v<O, float>;
#endif
        if constexpr (kVector) {
          // 16 channels at a time, the same sums in the same order as the loop below; bf16
          // rounded by vcvtneps2bf16.
          auto put = [&](int xi, __m512 x) {
            if constexpr (std::is_same_v<O, float>) {
              _mm512_storeu_ps(v + xi * plane + c, x);
            } else {
#if defined(__AVX512BF16__)
              _mm256_storeu_si256(reinterpret_cast<__m256i*>(v + xi * plane + c),
                                  (__m256i)_mm512_cvtneps_pbh(x));
#endif
            }
          };
          for (; c + 16 <= C; c += 16) {
            __m512 d[4][4];
            for (int i = 0; i < 4; ++i)
              for (int j = 0; j < 4; ++j) d[i][j] = _mm512_loadu_ps(px[i][j] + c);
            __m512 r[4][4];
            for (int j = 0; j < 4; ++j) {
              r[0][j] = _mm512_sub_ps(d[0][j], d[2][j]);
              r[1][j] = _mm512_add_ps(d[1][j], d[2][j]);
              r[2][j] = _mm512_sub_ps(d[2][j], d[1][j]);
              r[3][j] = _mm512_sub_ps(d[1][j], d[3][j]);
            }
            for (int i = 0; i < 4; ++i) {
              put(i * 4 + 0, _mm512_sub_ps(r[i][0], r[i][2]));
              put(i * 4 + 1, _mm512_add_ps(r[i][1], r[i][2]));
              put(i * 4 + 2, _mm512_sub_ps(r[i][2], r[i][1]));
              put(i * 4 + 3, _mm512_sub_ps(r[i][1], r[i][3]));
            }
          }
        }
#endif
#pragma GCC ivdep
        for (; c < C; ++c) {
          T r[4][4];
          for (int j = 0; j < 4; ++j) {
            r[0][j] = px[0][j][c] - px[2][j][c];
            r[1][j] = px[1][j][c] + px[2][j][c];
            r[2][j] = px[2][j][c] - px[1][j][c];
            r[3][j] = px[1][j][c] - px[3][j][c];
          }
          for (int i = 0; i < 4; ++i) {
            v[(i * 4 + 0) * plane + c] = Store<O>(r[i][0] - r[i][2]);
            v[(i * 4 + 1) * plane + c] = Store<O>(r[i][1] + r[i][2]);
            v[(i * 4 + 2) * plane + c] = Store<O>(r[i][2] - r[i][1]);
            v[(i * 4 + 3) * plane + c] = Store<O>(r[i][1] - r[i][3]);
          }
        }
        if constexpr (!std::is_same_v<O, T>)
          for (int xi = 0; xi < 16; ++xi)
            std::fill(v + xi * plane + C, v + xi * plane + k.ld, O(0));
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

// Rows of a (planes of rows x ld, fp32) -> bf16 rows of `lo` values, an odd count padded
// with a zero.
void ToBf16Rows(std::vector<uint16_t>& out, const float* a, int64_t rows, int64_t n, int64_t ld) {
  const int64_t ne = n + (n & 1);
  out.resize(rows * ne);
  for (int64_t r = 0; r < rows; ++r) {
    uint16_t* o = out.data() + r * ne;
    ToBf16Row(o, a + r * ld, n);
    if (ne > n) o[n] = 0;
  }
}

template <typename T>
void winograd_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
                      int64_t W, int64_t C, int64_t OC, bool bf16) {
  const int64_t OCp = Padded<T>(OC), Ce = C + (C & 1);
  const WinoBlock first = MakeBlock(0, B, H, W, OCp);
  std::vector<T>& U = scratch<T>(5);  // U[xi]: (C x OCp)
  U.assign(16 * C * OCp, T(0));
  wino_weights(U.data(), C * OCp, OCp, 1, weight, C, OC);
  std::vector<T>& V = scratch<T>(6);                  // V[xi]: (nt x C)
  std::vector<T>& M = scratch<T>(7);                  // M[xi]: (nt x OCp)
  std::vector<uint16_t>& V16 = scratch<uint16_t>(0);  // V[xi] in bf16: (nt x Ce)
  std::vector<uint32_t>& Up = scratch<uint32_t>(0);   // U[xi] in bf16 pairs: (Ce/2 x OCp)
  if constexpr (std::is_same_v<T, float>) {
    if (bf16) {
      V16.resize(16 * first.nt * Ce);
      PackPairs(Up, U.data(), 16, C, OCp, OCp);
    }
  }
  if (!bf16) V.resize(16 * first.nt * C);
  M.resize(16 * first.nt * OCp);
  std::vector<T>& zeros = scratch<T>(8);
  zeros.assign(std::max(C, OC), T(0));
  std::vector<T>& sink = scratch<T>(9);
  sink.resize(16 * std::max(C, OC));
  for (int64_t b0 = 0; b0 < B; b0 += first.nb) {
    WinoBlock k = MakeBlock(b0, B, H, W, bf16 ? Ce : C);
    const int64_t nt = k.nt;
    if constexpr (std::is_same_v<T, float>) {
      if (bf16) {
        wino_input(V16.data(), inp, k, C, zeros.data());
        const auto* v32 = reinterpret_cast<const uint32_t*>(V16.data());
        for (int xi = 0; xi < 16; ++xi)
          gemm_nn_bf16(M.data() + xi * nt * OCp, OCp, v32 + xi * nt * Ce / 2, Ce / 2, 1,
                       Up.data() + xi * (Ce / 2) * OCp, OCp, nt, Ce / 2, OCp, false);
      }
    }
    if (!bf16) {
      wino_input(V.data(), inp, k, C, zeros.data());
      for (int xi = 0; xi < 16; ++xi)
        gemm_nn(M.data() + xi * nt * OCp, OCp, V.data() + xi * nt * C, C, 1,
                U.data() + xi * C * OCp, OCp, nt, C, OCp, false);
    }
    k.ld = OCp;
    wino_output(out, M.data(), bias ? bias : zeros.data(), k, OC, sink.data());
  }
}

template <typename T>
void winograd_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                       int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC, bool bf16) {
  const int64_t Cp = Padded<T>(C), OCp = Padded<T>(OC), OCe = OC + (OC & 1), HW = H * W;
  const WinoBlock first = MakeBlock(0, B, H, W, OCp);
  std::vector<T>& UT = scratch<T>(5);                 // U[xi] transposed: (OC x Cp)
  std::vector<uint32_t>& UTp = scratch<uint32_t>(0);  // in bf16 pairs along oc: (OCe/2 x Cp)
  if (dinp) {
    UT.assign(16 * OC * Cp, T(0));
    wino_weights(UT.data(), OC * Cp, 1, Cp, weight, C, OC);
    if constexpr (std::is_same_v<T, float>)
      if (bf16) PackPairs(UTp, UT.data(), 16, OC, Cp, Cp);
  }
  std::vector<T>& dU = scratch<T>(10);  // dU[xi]: (C x OCp)
  if (dweight) dU.assign(16 * C * OCp, T(0));
  std::vector<T>& V = scratch<T>(6);                   // V[xi]: (nt x C)
  std::vector<T>& dM = scratch<T>(7);                  // dM[xi]: (nt x OCp)
  std::vector<T>& dV = scratch<T>(11);                 // dV[xi]: (nt x Cp)
  std::vector<uint16_t>& dM16 = scratch<uint16_t>(1);  // dM[xi] in bf16: (nt x OCe)
  std::vector<uint32_t>& Vp = scratch<uint32_t>(1);    // V[xi] in pairs along t: (nt/2 x C)
  std::vector<uint32_t>& dMp = scratch<uint32_t>(2);   // dM[xi] in pairs along t: (nt/2 x OCp)
  V.resize(16 * first.nt * C);
  dM.resize(16 * first.nt * OCp);
  dV.resize(16 * first.nt * Cp);
  std::vector<T>& zeros = scratch<T>(8);
  zeros.assign(std::max(C, OC), T(0));
  std::vector<T>& sink = scratch<T>(9);
  sink.resize(16 * std::max(C, OC));
  for (int64_t b0 = 0; b0 < B; b0 += first.nb) {
    WinoBlock k = MakeBlock(b0, B, H, W, OCp);
    const int64_t nt = k.nt, ntp = (nt + 1) / 2;
    wino_output_backward(dM.data(), dout, k, OC, zeros.data());
    if (dweight) {
      k.ld = C;
      wino_input(V.data(), inp, k, C, zeros.data());
      // dU[xi] += V[xi]' dM[xi]: rows c, depth the block's tiles.
      bool done = false;
      if constexpr (std::is_same_v<T, float>) {
        if (bf16) {
          PackPairs(Vp, V.data(), 16, nt, C, C);
          PackPairs(dMp, dM.data(), 16, nt, OCp, OCp);
          for (int xi = 0; xi < 16; ++xi)
            gemm_nn_bf16(dU.data() + xi * C * OCp, OCp, Vp.data() + xi * ntp * C, 1, C,
                         dMp.data() + xi * ntp * OCp, OCp, C, ntp, OCp, true);
          done = true;
        }
      }
      if (!done)
        for (int xi = 0; xi < 16; ++xi)
          gemm_nn(dU.data() + xi * C * OCp, OCp, V.data() + xi * nt * C, 1, C,
                  dM.data() + xi * nt * OCp, OCp, C, nt, OCp, true);
    }
    if (dbias) add_column_sums(dbias, dout + b0 * HW * OC, k.nb * HW, OC);
    if (dinp) {
      bool done = false;
      if constexpr (std::is_same_v<T, float>) {
        if (bf16) {
          ToBf16Rows(dM16, dM.data(), 16 * nt, OC, OCp);
          const auto* m32 = reinterpret_cast<const uint32_t*>(dM16.data());
          for (int xi = 0; xi < 16; ++xi)
            gemm_nn_bf16(dV.data() + xi * nt * Cp, Cp, m32 + xi * nt * OCe / 2, OCe / 2, 1,
                         UTp.data() + xi * (OCe / 2) * Cp, Cp, nt, OCe / 2, Cp, false);
          done = true;
        }
      }
      if (!done)
        for (int xi = 0; xi < 16; ++xi)
          gemm_nn(dV.data() + xi * nt * Cp, Cp, dM.data() + xi * nt * OCp, OCp, 1,
                  UT.data() + xi * OC * Cp, Cp, nt, OC, Cp, false);
      k.ld = Cp;
      wino_input_backward(dinp, dV.data(), k, C, sink.data());
    }
  }
  if (dweight) wino_weights_backward(dweight, dU.data(), OCp, C, OC);
}

}  // namespace

namespace {
template <typename T>
bool UsesBf16(Compute compute) {
  return std::is_same_v<T, float> && compute == Compute::kBf16;
}
}  // namespace

ConvAlgo ResolveConvAlgo(ConvAlgo algo, int64_t C, int64_t OC) {
  if (algo != ConvAlgo::kAuto) return algo;
  return C >= 8 && OC >= 8 ? ConvAlgo::kWinograd : ConvAlgo::kIm2col;
}

template <typename T>
void conv3x3_forward(T* out, const T* inp, const T* weight, const T* bias, int64_t B, int64_t H,
                     int64_t W, int64_t C, int64_t OC, ConvAlgo algo, Compute compute) {
  if (ResolveConvAlgo(algo, C, OC) == ConvAlgo::kWinograd)
    winograd_forward(out, inp, weight, bias, B, H, W, C, OC, UsesBf16<T>(compute));
  else
    im2col_forward(out, inp, weight, bias, B, H, W, C, OC);
}

template <typename T>
void conv3x3_backward(T* dinp, T* dweight, T* dbias, const T* dout, const T* inp, const T* weight,
                      int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC, ConvAlgo algo,
                      Compute compute) {
  if (ResolveConvAlgo(algo, C, OC) == ConvAlgo::kWinograd)
    winograd_backward(dinp, dweight, dbias, dout, inp, weight, B, H, W, C, OC,
                      UsesBf16<T>(compute));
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
                                   int64_t, int64_t, ConvAlgo, Compute);                          \
  template void conv3x3_backward<T>(T*, T*, T*, const T*, const T*, const T*, int64_t, int64_t,   \
                                    int64_t, int64_t, int64_t, ConvAlgo, Compute);                \
  template void conv3x3_reference<T>(T*, const T*, const T*, const T*, int64_t, int64_t, int64_t, \
                                     int64_t, int64_t);                                           \
  template void nchw_to_nhwc<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);                \
  template void nhwc_to_nchw<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);                \
  template void nhwc_to_nchw_backward<T>(T*, const T*, int64_t, int64_t, int64_t, int64_t);

SRMT_INSTANTIATE(float)
SRMT_INSTANTIATE(double)
#undef SRMT_INSTANTIATE

}  // namespace srmt::nn
