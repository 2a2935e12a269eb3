// GraphBLAS init and error checking.
#include "env_server/map/graphblas.hpp"

#include <fmt/format.h>

#include <mutex>
#include <stdexcept>

#include "common/util/enum_names.hpp"
namespace srmt::env {
namespace {

constexpr util::EnumName<GrB_Info> kInfoNames[] = {
    {GrB_SUCCESS, "GrB_SUCCESS"},
    {GrB_NO_VALUE, "GrB_NO_VALUE"},
    {GrB_UNINITIALIZED_OBJECT, "GrB_UNINITIALIZED_OBJECT"},
    {GrB_NULL_POINTER, "GrB_NULL_POINTER"},
    {GrB_INVALID_VALUE, "GrB_INVALID_VALUE"},
    {GrB_INVALID_INDEX, "GrB_INVALID_INDEX"},
    {GrB_DOMAIN_MISMATCH, "GrB_DOMAIN_MISMATCH"},
    {GrB_DIMENSION_MISMATCH, "GrB_DIMENSION_MISMATCH"},
    {GrB_OUTPUT_NOT_EMPTY, "GrB_OUTPUT_NOT_EMPTY"},
    {GrB_NOT_IMPLEMENTED, "GrB_NOT_IMPLEMENTED"},
    {GrB_PANIC, "GrB_PANIC"},
    {GrB_OUT_OF_MEMORY, "GrB_OUT_OF_MEMORY"},
    {GrB_INSUFFICIENT_SPACE, "GrB_INSUFFICIENT_SPACE"},
    {GrB_INVALID_OBJECT, "GrB_INVALID_OBJECT"},
    {GrB_INDEX_OUT_OF_BOUNDS, "GrB_INDEX_OUT_OF_BOUNDS"},
    {GrB_EMPTY_OBJECT, "GrB_EMPTY_OBJECT"}};

const char* InfoName(GrB_Info info) { return util::NameIn(kInfoNames, info, "unknown GrB_Info"); }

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
