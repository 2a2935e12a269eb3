// gemm_nn: register tiles of R rows x NV vectors, GCC vector extensions (explicit 512-bit
// vectors, so not limited by the build's -mprefer-vector-width=256, which applies to the
// auto-vectoriser; GCC splits them where the target has no AVX-512). On the project's 2-core
// EPYC (AVX-512, full-width FMA units) the Winograd convolution ran 2.2x im2col-with-Eigen
// with these 512-bit tiles and 1.4x with 256-bit ones (bench_conv).
#include "common/nn/gemm.hpp"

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

template <typename T, int NV>
void Panel(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
           int64_t rows, int64_t K, bool acc) {
  constexpr int R = 6;
  int64_t r = 0;
  for (; r + R <= rows; r += R)
    Tile<T, R, NV>(c + r * ldc, ldc, a + r * ar, ar, ak, b, ldb, K, acc);
  T* cr = c + r * ldc;
  const T* arow = a + r * ar;
  switch (rows - r) {
    case 5:
      Tile<T, 5, NV>(cr, ldc, arow, ar, ak, b, ldb, K, acc);
      break;
    case 4:
      Tile<T, 4, NV>(cr, ldc, arow, ar, ak, b, ldb, K, acc);
      break;
    case 3:
      Tile<T, 3, NV>(cr, ldc, arow, ar, ak, b, ldb, K, acc);
      break;
    case 2:
      Tile<T, 2, NV>(cr, ldc, arow, ar, ak, b, ldb, K, acc);
      break;
    case 1:
      Tile<T, 1, NV>(cr, ldc, arow, ar, ak, b, ldb, K, acc);
      break;
    default:
      break;
  }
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
      int64_t j = 0;
      for (; j + 4 * L <= cols; j += 4 * L)
        Panel<T, 4>(cb + j, ldc, ab, ar, ak, bb + j, ldb, nr, nk, acc);
      switch ((cols - j) / L) {
        case 3:
          Panel<T, 3>(cb + j, ldc, ab, ar, ak, bb + j, ldb, nr, nk, acc);
          break;
        case 2:
          Panel<T, 2>(cb + j, ldc, ab, ar, ak, bb + j, ldb, nr, nk, acc);
          break;
        case 1:
          Panel<T, 1>(cb + j, ldc, ab, ar, ak, bb + j, ldb, nr, nk, acc);
          break;
        default:
          break;
      }
      j += (cols - j) / L * L;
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

template void gemm_nn<float>(float*, int64_t, const float*, int64_t, int64_t, const float*, int64_t,
                             int64_t, int64_t, int64_t, bool);
template void gemm_nn<double>(double*, int64_t, const double*, int64_t, int64_t, const double*,
                              int64_t, int64_t, int64_t, int64_t, bool);

}  // namespace srmt::nn
