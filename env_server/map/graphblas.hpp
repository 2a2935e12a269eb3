// SuiteSparse:GraphBLAS plumbing: one-time init, checked calls and owning handles.
#pragma once

// GraphBLAS.h declares C functions without its own extern "C" (it wraps only its C++ complex
// types in extern "C++"), so C++ code must include it through this header.
extern "C" {
#include <GraphBLAS.h>
}

#include <memory>
#include <type_traits>

namespace srmt::env {

// Calls GrB_init exactly once per process (thread-safe); every GraphBLAS user calls this first.
// GrB_finalize is never called: other threads may still hold objects at exit.
void EnsureGraphBlas();

// Throws std::runtime_error naming `function` and the GrB_Info code unless info is GrB_SUCCESS
// (or GrB_NO_VALUE, which scalar extraction uses for "no entry").
void CheckGrB(GrB_Info info, const char* function);

#define SRMT_GRB(call) ::srmt::env::CheckGrB((call), #call)

struct GrBVectorFree {
  void operator()(GrB_Vector v) const { GrB_Vector_free(&v); }
};
struct GrBMatrixFree {
  void operator()(GrB_Matrix m) const { GrB_Matrix_free(&m); }
};
// GrB_Vector and GrB_Matrix are pointers to opaque structs, so unique_ptr can own them.
using GrBVectorPtr = std::unique_ptr<std::remove_pointer_t<GrB_Vector>, GrBVectorFree>;
using GrBMatrixPtr = std::unique_ptr<std::remove_pointer_t<GrB_Matrix>, GrBMatrixFree>;

GrBVectorPtr NewGrBVector(GrB_Type type, GrB_Index size);
GrBMatrixPtr NewGrBMatrix(GrB_Type type, GrB_Index rows, GrB_Index cols);

}  // namespace srmt::env
