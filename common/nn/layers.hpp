// Dense layers as forward/backward pairs (llm.c style): backward ADDS into gradient buffers.
// Rows are flattened batch positions (agents x envs x steps x tokens). Any d* pointer may be
// nullptr when that gradient is not wanted.
#pragma once

#include <cstdint>
#include <random>

namespace srmt::nn {

// torch nn.Linear: out = inp W^T + b, W (OC,C). bias may be nullptr.
template <typename T>
void linear_forward(T* out,           // (N,OC)
                    const T* inp,     // (N,C)
                    const T* weight,  // (OC,C)
                    const T* bias,    // (OC)
                    int64_t N, int64_t C, int64_t OC);
template <typename T>
void linear_backward(T* dinp,          // (N,C)
                     T* dweight,       // (OC,C)
                     T* dbias,         // (OC)
                     const T* dout,    // (N,OC)
                     const T* inp,     // (N,C)
                     const T* weight,  // (OC,C)
                     int64_t N, int64_t C, int64_t OC);

// GPT-2 Conv1D: out = inp W + b, W (C,OC).
template <typename T>
void conv1d_forward(T* out,           // (N,OC)
                    const T* inp,     // (N,C)
                    const T* weight,  // (C,OC)
                    const T* bias,    // (OC)
                    int64_t N, int64_t C, int64_t OC);
template <typename T>
void conv1d_backward(T* dinp,          // (N,C)
                     T* dweight,       // (C,OC)
                     T* dbias,         // (OC)
                     const T* dout,    // (N,OC)
                     const T* inp,     // (N,C)
                     const T* weight,  // (C,OC)
                     int64_t N, int64_t C, int64_t OC);

template <typename T>
void relu_forward(T* out, const T* inp, int64_t n);  // (n), may be in place
template <typename T>
void relu_backward(T* dinp, const T* dout, const T* out, int64_t n);  // (n); out = relu output

// GPT-2's gelu_new (tanh approximation).
template <typename T>
void gelu_forward(T* out, const T* inp, int64_t n);  // (n)
template <typename T>
void gelu_backward(T* dinp, const T* dout, const T* inp, int64_t n);  // (n)

// LayerNorm over the last dimension (biased variance), caches mean and 1/std per row.
template <typename T>
void layernorm_forward(T* out,           // (N,C)
                       T* mean,          // (N)
                       T* rstd,          // (N)
                       const T* inp,     // (N,C)
                       const T* weight,  // (C)
                       const T* bias,    // (C)
                       int64_t N, int64_t C, double eps = 1e-5);
template <typename T>
void layernorm_backward(T* dinp,          // (N,C)
                        T* dweight,       // (C)
                        T* dbias,         // (C)
                        const T* dout,    // (N,C)
                        const T* inp,     // (N,C)
                        const T* weight,  // (C)
                        const T* mean,    // (N)
                        const T* rstd,    // (N)
                        int64_t N, int64_t C);

// out[i] = table[ids[i]]; backward scatters-adds rows into dtable.
template <typename T>
void embedding_forward(T* out,              // (N,C)
                       const int32_t* ids,  // (N)
                       const T* table,      // (V,C)
                       int64_t N, int64_t C);
template <typename T>
void embedding_backward(T* dtable,           // (V,C)
                        const T* dout,       // (N,C)
                        const int32_t* ids,  // (N)
                        int64_t N, int64_t C);

// Inverted dropout: mask holds 0 or 1/(1-p); p == 0 copies. Never used in inference.
template <typename T>
void dropout_forward(T* out, T* mask, const T* inp, int64_t n, double p, std::mt19937_64& rng);
template <typename T>
void dropout_backward(T* dinp, const T* dout, const T* mask, int64_t n);

// Categorical distribution from logits: log-prob of `actions` and entropy, per row.
template <typename T>
void categorical_forward(T* log_prob,             // (N)
                         T* entropy,              // (N)
                         const T* logits,         // (N,A)
                         const int32_t* actions,  // (N)
                         int64_t N, int64_t A);
template <typename T>
void categorical_backward(T* dlogits,              // (N,A)
                          const T* dlog_prob,      // (N), may be nullptr
                          const T* dentropy,       // (N), may be nullptr
                          const T* logits,         // (N,A)
                          const int32_t* actions,  // (N)
                          int64_t N, int64_t A);

}  // namespace srmt::nn
