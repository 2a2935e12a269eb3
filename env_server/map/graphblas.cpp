// GraphBLAS init and error checking.
#include "env_server/map/graphblas.hpp"

#include <fmt/format.h>

#include <mutex>
#include <stdexcept>

namespace srmt::env {
namespace {

const char* InfoName(GrB_Info info) {
  switch (info) {
    case GrB_SUCCESS:
      return "GrB_SUCCESS";
    case GrB_NO_VALUE:
      return "GrB_NO_VALUE";
    case GrB_UNINITIALIZED_OBJECT:
      return "GrB_UNINITIALIZED_OBJECT";
    case GrB_NULL_POINTER:
      return "GrB_NULL_POINTER";
    case GrB_INVALID_VALUE:
      return "GrB_INVALID_VALUE";
    case GrB_INVALID_INDEX:
      return "GrB_INVALID_INDEX";
    case GrB_DOMAIN_MISMATCH:
      return "GrB_DOMAIN_MISMATCH";
    case GrB_DIMENSION_MISMATCH:
      return "GrB_DIMENSION_MISMATCH";
    case GrB_OUTPUT_NOT_EMPTY:
      return "GrB_OUTPUT_NOT_EMPTY";
    case GrB_NOT_IMPLEMENTED:
      return "GrB_NOT_IMPLEMENTED";
    case GrB_PANIC:
      return "GrB_PANIC";
    case GrB_OUT_OF_MEMORY:
      return "GrB_OUT_OF_MEMORY";
    case GrB_INSUFFICIENT_SPACE:
      return "GrB_INSUFFICIENT_SPACE";
    case GrB_INVALID_OBJECT:
      return "GrB_INVALID_OBJECT";
    case GrB_INDEX_OUT_OF_BOUNDS:
      return "GrB_INDEX_OUT_OF_BOUNDS";
    case GrB_EMPTY_OBJECT:
      return "GrB_EMPTY_OBJECT";
    default:
      return "unknown GrB_Info";
  }
}

}  // namespace

void EnsureGraphBlas() {
  static std::once_flag once;
  std::call_once(once, [] {
    // GrB_init fails if someone else in the process already initialised GraphBLAS; that is
    // fine as long as the library is usable, which GrB_getVersion confirms.
    const GrB_Info info = GrB_init(GrB_NONBLOCKING);
    if (info != GrB_SUCCESS && info != GrB_INVALID_VALUE) CheckGrB(info, "GrB_init");
    // One OpenMP thread per call: callers already run one environment per thread, and on a
    // 256x256 map GraphBLAS's own threads made components 10x slower (1.3 s vs 0.12 s) on the
    // 2 shared cores measured here. A user that wants parallel GraphBLAS can raise it later.
    CheckGrB(GxB_Global_Option_set_INT32(GxB_GLOBAL_NTHREADS, 1), "GxB_Global_Option_set");
#if defined(__SANITIZE_THREAD__)
    // GraphBLAS recycles small blocks through a free pool guarded by an OpenMP critical section
    // in the uninstrumented library, which ThreadSanitizer reports as races between the threads
    // that reuse a block. With the pool off those reports vanish (checked with 4 threads on one
    // MapGraph), so the tsan preset runs with it off.
    int64_t no_pool[64] = {};
    CheckGrB(GxB_Global_Option_set_INT64_ARRAY(GxB_MEMORY_POOL, no_pool),
             "GxB_Global_Option_set(GxB_MEMORY_POOL)");
#endif
  });
}

void CheckGrB(GrB_Info info, const char* function) {
  if (info == GrB_SUCCESS || info == GrB_NO_VALUE) [[likely]] {
    return;
  }
  throw std::runtime_error(
      fmt::format("GraphBLAS call {} failed: {} ({})", function, InfoName(info), int(info)));
}

GrBVectorPtr NewGrBVector(GrB_Type type, GrB_Index size) {
  EnsureGraphBlas();
  GrB_Vector v = nullptr;
  SRMT_GRB(GrB_Vector_new(&v, type, size));
  return GrBVectorPtr(v);
}

GrBMatrixPtr NewGrBMatrix(GrB_Type type, GrB_Index rows, GrB_Index cols) {
  EnsureGraphBlas();
  GrB_Matrix m = nullptr;
  SRMT_GRB(GrB_Matrix_new(&m, type, rows, cols));
  return GrBMatrixPtr(m);
}

}  // namespace srmt::env
