// The model's own matrix product for the shapes where it beats Eigen's on this project's CPUs
// (bench_conv, docs/srmt-model.md): explicit 512-bit vectors, 6 x 64 register tiles, and one
// chain of fused multiply-adds per output in k order whatever the output's place in the
// matrix, so a row's result never depends on the other rows (a decentralised agent computes
// its one row bit for bit as the centralised batch does).
#pragma once

#include <cstdint>

namespace srmt::nn {

// Values per vector register of the kernels (16 floats, 8 doubles).
template <typename T>
constexpr int64_t kGemmLanes = 64 / int64_t(sizeof(T));

// c (rows x cols, row stride ldc) = a * b, or += when `accumulate`; a(r,k) = a[r*ar + k*ak]
// (a row-major matrix: ar = its row stride, ak = 1; its transpose: ar = 1, ak = row stride);
// b row-major (K x cols, row stride ldb). Blocked over rows and k for the caches; when
// accumulating, each output's chain starts from its old value.
template <typename T>
void gemm_nn(T* c, int64_t ldc, const T* a, int64_t ar, int64_t ak, const T* b, int64_t ldb,
             int64_t rows, int64_t K, int64_t cols, bool accumulate);

// The same product of bf16 operands with fp32 sums: a and b hold pairs of bf16 in 32-bit words
// (the even-indexed element in the low half; b's pairs run along k: b[kp][j] holds
// b[2kp][j] and b[2kp+1][j]), KP pairs deep; cols a multiple of 16. AVX-512 BF16 dot products
// (vdpbf16ps) where the CPU has them, the same sums in scalar code elsewhere; one chain per
// output in kp order, as gemm_nn. No cache blocking: its callers' operands are small (a
// Winograd block).
void gemm_nn_bf16(float* c, int64_t ldc, const uint32_t* a, int64_t ar, int64_t ak,
                  const uint32_t* b, int64_t ldb, int64_t rows, int64_t KP, int64_t cols,
                  bool accumulate);

}  // namespace srmt::nn
