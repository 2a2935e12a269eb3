// Multi-head scaled dot-product attention over strided query/key/value buffers.
// One kernel serves GPT-2's causal self-attention (q,k,v interleaved in c_attn's (B,T,3C)
// output) and cross-attention to a shared set of keys per environment (kv_set maps each row
// to its set, so keys and values are computed once per environment, not once per agent).
#pragma once

#include <cstdint>
#include <random>

namespace srmt::nn {

struct AttentionShape {
  int64_t B = 0;              // rows
  int64_t Tq = 0;             // queries per row
  int64_t Tk = 0;             // keys per set
  int64_t C = 0;              // width (NH heads of C/NH)
  int64_t NH = 1;             // heads
  int64_t q_tok_stride = 0;   // elements between consecutive queries of a row
  int64_t q_row_stride = 0;   // elements between rows of q
  int64_t kv_tok_stride = 0;  // elements between consecutive keys (and values) of a set
  int64_t kv_set_stride = 0;  // elements between sets
};

// att holds softmax probabilities before dropout. kv_set (B) picks row b's key set (nullptr:
// set b). q_pos (Tq), when given, makes it causal: query i sees keys j <= q_pos[i]. With
// dropout_p > 0, drop_mask (B,NH,Tq,Tk) receives the inverted-dropout mask drawn from rng.
template <typename T>
void attention_forward(T* out,                 // (B,Tq,C)
                       T* att,                 // (B,NH,Tq,Tk)
                       T* drop_mask,           // (B,NH,Tq,Tk) or nullptr
                       const T* q,             // strided (B,Tq,C)
                       const T* k,             // strided (sets,Tk,C)
                       const T* v,             // strided (sets,Tk,C)
                       const int32_t* kv_set,  // (B) or nullptr
                       const int32_t* q_pos,   // (Tq) or nullptr
                       const AttentionShape& s, double dropout_p = 0.0,
                       std::mt19937_64* rng = nullptr);

// Gradients land in buffers laid out like q, k and v (same strides); they are ADDED.
template <typename T>
void attention_backward(T* dq, T* dk, T* dv,
                        const T* dout,       // (B,Tq,C)
                        const T* att,        // (B,NH,Tq,Tk)
                        const T* drop_mask,  // (B,NH,Tq,Tk) or nullptr
                        const T* q, const T* k, const T* v, const int32_t* kv_set,
                        const int32_t* q_pos, const AttentionShape& s);

}  // namespace srmt::nn
