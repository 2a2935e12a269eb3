// gemm_nn: register tiles of R rows x NV vectors, GCC vector extensions (explicit 512-bit
// vectors, so not limited by the build's -mprefer-vector-width=256, which applies to the
// auto-vectoriser; GCC splits them where the target has no AVX-512). On the project's 2-core
// EPYC (AVX-512, full-width FMA units) the Winograd convolution ran 2.2x im2col-with-Eigen
// with these 512-bit tiles and 1.4x with 256-bit ones (bench_conv).
#include "common/nn/gemm.hpp"

#if defined(__AVX512BF16__) && defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/nn/tensor.hpp"

namespace srmt::nn {
namespace {

template <typename T>
struct Simd {
  typedef T V __attribute__((vector_size(64)));
};

// Rows and depth per cache block: a block's a (256 x 512) and a 64-column panel of b
// (512 x 64) stay in L2 while the tiles sweep them.
constexpr int64_t kRowBlock = 256, kDepthBlock = 512;

template <typename T, int R, int NV>
void Tile(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb, int64_t K,
          bool accumulate) {
  using V = typename Simd<T>::V;
  constexpr int64_t L = kGemmLanes<T>;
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

// The last cols % L columns: the same chains, one scalar fused multiply-add at a time.
template <typename T>
void TailColumns(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
                 int64_t rows, int64_t K, int64_t n, bool accumulate) {
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t j = 0; j < n; ++j) {
      T s = accumulate ? c[r * ldc + j] : T(0);
      for (int64_t k = 0; k < K; ++k) s = std::fma(a[r * ar + k * ak], b[k * ldb + j], s);
      c[r * ldc + j] = s;
    }
}

// Calls f.template operator()<R, NV>(r, j) for the register tiles covering rows x cols: rows
// in tiles of 6 (then one of the remainder), columns in tiles of 4 vectors of `lanes` (then one
// of 1-3 vectors), column tile by column tile. Returns the columns covered (whole vectors).
template <int NV, typename F>
void TileRows(int64_t rows, int64_t j, F& f) {
  int64_t r = 0;
  for (; r + 6 <= rows; r += 6) f.template operator()<6, NV>(r, j);
  switch (rows - r) {
    case 5:
      f.template operator()<5, NV>(r, j);
      break;
    case 4:
      f.template operator()<4, NV>(r, j);
      break;
    case 3:
      f.template operator()<3, NV>(r, j);
      break;
    case 2:
      f.template operator()<2, NV>(r, j);
      break;
    case 1:
      f.template operator()<1, NV>(r, j);
      break;
    default:
      break;
  }
}

template <typename F>
int64_t ForEachTile(int64_t rows, int64_t cols, int64_t lanes, F&& f) {
  int64_t j = 0;
  for (; j + 4 * lanes <= cols; j += 4 * lanes) TileRows<4>(rows, j, f);
  switch ((cols - j) / lanes) {
    case 3:
      TileRows<3>(rows, j, f);
      break;
    case 2:
      TileRows<2>(rows, j, f);
      break;
    case 1:
      TileRows<1>(rows, j, f);
      break;
    default:
      break;
  }
  return j + (cols - j) / lanes * lanes;
}

inline float FromBf16(uint32_t h) {
  const uint32_t u = h << 16;
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}

// c[r][j] (+)= sum over the KP pairs kp of a(r,kp) . b[kp][j], for r < R and j < 16*NV;
// a(r,kp) = a[r*ar + kp*ak], b[kp][j] = b[kp*ldb + j], each a pair; fp32 accumulation, one
// chain per output in kp order (as gemm_nn, whatever the row's place in a block).
template <int R, int NV>
void bf16_tile(float* c, int64_t ldc, const uint32_t* a, int64_t ar, int64_t ak, const uint32_t* b,
               int64_t ldb, int64_t KP, bool accumulate) {
#if defined(__AVX512BF16__) && defined(__AVX512F__)
  __m512 s[R][NV];
  for (int r = 0; r < R; ++r)
    for (int j = 0; j < NV; ++j)
      s[r][j] = accumulate ? _mm512_loadu_ps(c + r * ldc + j * 16) : _mm512_setzero_ps();
  for (int64_t kp = 0; kp < KP; ++kp) {
    __m512bh bv[NV];
    for (int j = 0; j < NV; ++j) bv[j] = (__m512bh)_mm512_loadu_si512(b + kp * ldb + j * 16);
    for (int r = 0; r < R; ++r) {
      const __m512bh av = (__m512bh)_mm512_set1_epi32(int(a[r * ar + kp * ak]));
      for (int j = 0; j < NV; ++j) s[r][j] = _mm512_dpbf16_ps(s[r][j], av, bv[j]);
    }
  }
  for (int r = 0; r < R; ++r)
    for (int j = 0; j < NV; ++j) _mm512_storeu_ps(c + r * ldc + j * 16, s[r][j]);
#else
  for (int r = 0; r < R; ++r)
    for (int j = 0; j < 16 * NV; ++j) {
      float s = accumulate ? c[r * ldc + j] : 0.f;
      for (int64_t kp = 0; kp < KP; ++kp) {
        const uint32_t x = a[r * ar + kp * ak], y = b[kp * ldb + j];
        s += FromBf16(x & 0xffffu) * FromBf16(y & 0xffffu) + FromBf16(x >> 16) * FromBf16(y >> 16);
      }
      c[r * ldc + j] = s;
    }
#endif
}

}  // namespace

template <typename T>
void gemm_nn(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
             int64_t rows, int64_t K, int64_t cols, bool accumulate) {
  constexpr int64_t L = kGemmLanes<T>;
  if (K == 0) {
    if (!accumulate)
      for (int64_t r = 0; r < rows; ++r) std::fill_n(c + r * ldc, cols, T(0));
    return;
  }
  // Row blocks run on the model's threads when called outside a parallel region (the shared
  // memory's keys/values, before the row workers start); each output is still one thread's
  // one chain, so the bits do not depend on the thread count.
  const int64_t row_blocks = (rows + kRowBlock - 1) / kRowBlock;
  const bool parallel = !omp_in_parallel() && NumThreads() > 1 && row_blocks > 1 &&
                        double(rows) * double(K) * double(cols) > double(1 << 22);
  const int threads = parallel ? int(std::min<int64_t>(NumThreads(), row_blocks)) : 1;
  auto block = [&](int64_t rb) {
    const int64_t r0 = rb * kRowBlock;
    const int64_t nr = std::min(kRowBlock, rows - r0);
    for (int64_t k0 = 0; k0 < K; k0 += kDepthBlock) {
      const int64_t nk = std::min(kDepthBlock, K - k0);
      const bool acc = accumulate || k0 > 0;
      T* cb = c + r0 * ldc;
      const T* ab = a + r0 * ar + k0 * ak;
      const T* bb = b + k0 * ldb;
      const int64_t j = ForEachTile(nr, cols, L, [&]<int R, int NV>(int64_t r, int64_t jj) {
        Tile<T, R, NV>(cb + r * ldc + jj, ldc, ab + r * ar, ar, ak, bb + jj, ldb, nk, acc);
      });
      if (j < cols) TailColumns(cb + j, ldc, ab, ar, ak, bb + j, ldb, nr, nk, cols - j, acc);
    }
  };
  // Only a real team enters OpenMP: an outlined one-thread region around every product cost
  // the Winograd convolution 25% (bench_conv).
  if (threads > 1) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t rb = 0; rb < row_blocks; ++rb) block(rb);
  } else {
    for (int64_t rb = 0; rb < row_blocks; ++rb) block(rb);
  }
}

void gemm_nn_bf16(float* c, int64_t ldc, const uint32_t* a, int64_t ar, int64_t ak,
                  const uint32_t* b, int64_t ldb, int64_t rows, int64_t KP, int64_t cols,
                  bool accumulate) {
  ForEachTile(rows, cols, 16, [&]<int R, int NV>(int64_t r, int64_t j) {
    bf16_tile<R, NV>(c + r * ldc + j, ldc, a + r * ar, ar, ak, b + j, ldb, KP, accumulate);
  });
}

template void gemm_nn<float>(float*, int64_t, const float*, int64_t, int64_t, const float*, int64_t,
                             int64_t, int64_t, int64_t, bool);
template void gemm_nn<double>(double*, int64_t, const double*, int64_t, int64_t, const double*,
                              int64_t, int64_t, int64_t, int64_t, bool);

}  // namespace srmt::nn
