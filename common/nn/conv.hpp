// 3x3 convolution, stride 1, padding 1, lowered to one GEMM per block of images (im2col).
// Activations are channels-last (B,H,W,C) inside the network; weights keep torch's
// (OC,C,3,3) layout. Backward ADDS into dinp, dweight and dbias (each may be nullptr).
#pragma once

#include <cstdint>

namespace srmt::nn {

template <typename T>
void conv3x3_forward(T* out,           // (B,H,W,OC)
                     const T* inp,     // (B,H,W,C)
                     const T* weight,  // (OC,C,3,3)
                     const T* bias,    // (OC)
                     int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC);
template <typename T>
void conv3x3_backward(T* dinp,          // (B,H,W,C)
                      T* dweight,       // (OC,C,3,3)
                      T* dbias,         // (OC)
                      const T* dout,    // (B,H,W,OC)
                      const T* inp,     // (B,H,W,C)
                      const T* weight,  // (OC,C,3,3)
                      int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC);

// Direct 7-loop convolution in torch's NCHW layout: the test oracle for conv3x3_forward.
template <typename T>
void conv3x3_reference(T* out,           // (B,OC,H,W)
                       const T* inp,     // (B,C,H,W)
                       const T* weight,  // (OC,C,3,3)
                       const T* bias,    // (OC)
                       int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC);

// Layout changes between torch's (B,C,H,W) and channels-last (B,H,W,C); the backward of one
// is the other, adding.
template <typename T>
void nchw_to_nhwc(T* out, const T* inp, int64_t B, int64_t C, int64_t H, int64_t W);
template <typename T>
void nhwc_to_nchw(T* out, const T* inp, int64_t B, int64_t C, int64_t H, int64_t W);
template <typename T>
void nhwc_to_nchw_backward(T* dinp,        // (B,H,W,C)
                           const T* dout,  // (B,C,H,W)
                           int64_t B, int64_t C, int64_t H, int64_t W);

}  // namespace srmt::nn
