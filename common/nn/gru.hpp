// One step of torch.nn.GRU's cell as a forward/backward pair (PyTorch's gate order r, z, n):
//   gi = x W_ih^T + b_ih, gh = h W_hh^T + b_hh (N,3H)
//   r = sigmoid(gi_r + gh_r), z = sigmoid(gi_z + gh_z), n = tanh(gi_n + r * gh_n)
//   h' = (1 - z) * n + z * h
// The forward keeps gi, gh, r, z, n for the backward; the backward ADDS into every gradient.
#pragma once

#include <cstdint>

namespace srmt::nn {

template <typename T>
void gru_cell_forward(T* h_out,                      // (N,H)
                      T* gi, T* gh,                  // (N,3H) kept for the backward
                      T* r, T* z, T* n,              // (N,H) kept for the backward
                      const T* x, const T* h,        // (N,H) input, previous hidden state
                      const T* w_ih, const T* b_ih,  // (3H,H), (3H)
                      const T* w_hh, const T* b_hh,  // (3H,H), (3H)
                      int64_t N, int64_t H);

template <typename T>
void gru_cell_backward(T* dx, T* dh,                        // (N,H) added into
                       T* dw_ih, T* db_ih,                  // (3H,H), (3H) added into
                       T* dw_hh, T* db_hh,                  // (3H,H), (3H) added into
                       T* dgi, T* dgh,                      // (N,3H) work buffers, zero on entry
                       const T* dh_out,                     // (N,H)
                       const T* gh,                         // (N,3H) of the forward
                       const T* r, const T* z, const T* n,  // (N,H) of the forward
                       const T* x, const T* h,              // (N,H) the forward's inputs
                       const T* w_ih, const T* w_hh,        // (3H,H)
                       int64_t N, int64_t H);

}  // namespace srmt::nn
