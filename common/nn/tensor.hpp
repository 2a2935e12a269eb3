// Row-major Eigen views over raw buffers, the one way the layers touch matrices.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace srmt::nn {

template <typename T>
using MatRM = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using MapMat = Eigen::Map<MatRM<T>>;
template <typename T>
using CMapMat = Eigen::Map<const MatRM<T>>;
template <typename T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using MapVec = Eigen::Map<Vec<T>>;
template <typename T>
using CMapVec = Eigen::Map<const Vec<T>>;
template <typename T>
using MapRow = Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>;
template <typename T>
using CMapRow = Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>;

// dst(OC) += the column sums of g (N,OC), each column summed in row order. Eigen's
// `MapRow(dst) += g.colwise().sum()` vectorises from dst's first aligned element, so its
// rounding depends on where dst lies in memory; parameter gradients must not (a resumed run
// reproduces an uninterrupted one bitwise).
template <typename T>
void add_column_sums(T* dst, const T* g, int64_t N, int64_t OC) {
  for (int64_t r = 0; r < N; ++r) {
    const T* row = g + r * OC;
    for (int64_t c = 0; c < OC; ++c) dst[c] += row[c];
  }
}

// Threads the model may use (its row workers, and Eigen's GEMMs outside them); 1, the
// default, disables threading. Other OpenMP users in the process are not affected.
void SetNumThreads(int n);
int NumThreads();

// For its lifetime, NumThreads() on this thread is `n` (n <= 0: unchanged), whatever the
// process's count: the learner's SGD step on all cores while rollout-worker threads in the
// same process infer on one each.
class ThreadCountScope {
 public:
  explicit ThreadCountScope(int n);
  ~ThreadCountScope();
  ThreadCountScope(const ThreadCountScope&) = delete;
  ThreadCountScope& operator=(const ThreadCountScope&) = delete;

 private:
  int previous_;
};

// Keeps large blocks (GEMM packing buffers, activation arenas) in the heap instead of fresh
// mmap()s that page-fault on every call: raises glibc's mmap and trim thresholds. Process-
// wide, so only executables call it (srmt_model, actor, learner), once at start.
void TuneAllocator();

}  // namespace srmt::nn
