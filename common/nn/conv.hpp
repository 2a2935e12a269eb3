// 3x3 convolution, stride 1, padding 1. Activations are channels-last (B,H,W,C) inside the
// network; weights keep torch's (OC,C,3,3) layout. Backward ADDS into dinp, dweight and dbias
// (each may be nullptr). Two algorithms compute it:
// - im2col: one GEMM of depth 9C per block of images (every multiply of the direct
//   convolution);
// - Winograd F(2x2,3x3): each 4x4 input tile and each filter go to a 4x4 transform domain,
//   where the convolution is 16 GEMMs of depth C (16 multiplies per 2x2 outputs instead of 36,
//   2.25x fewer; 1.89x on 11x11 maps, whose 6x6 tiles cover 12x12). Backward runs the same
//   transforms transposed: dinp and dweight are the exact gradients of the Winograd forward.
//   Its rounding differs from the direct sum's by a few ulps of the inputs' magnitude
//   (tests/nn: 2e-6 relative in fp32 at C = 64).
// kAuto takes Winograd with at least 8 input and 8 output channels, where bench_conv measures
// it faster (1.5-1.7x at the lifelong encoder's 11x11 x 64, 1.3x at the Bottleneck's 5x5 x 8),
// and im2col below (the first convolution, of the few observation planes, where Winograd's
// depth-C GEMMs are too shallow: 0.8x forward at 3 -> 64). Both are deterministic: the same
// inputs give the same bits.
#pragma once

#include <cstdint>

namespace srmt::nn {

enum class ConvAlgo { kAuto, kIm2col, kWinograd };

// Arithmetic of the Winograd products: fp32, or bf16 operands (inputs and filters in the
// transform domain, and in backward the products' cotangents, rounded to nearest even) with
// fp32 accumulation: AVX-512 BF16 dot products where the CPU has them, the same sums in
// scalar code elsewhere. Everything else (transforms, im2col, biases, weights and gradients
// as stored) stays fp32; a double model computes in double whatever this says.
enum class Compute { kFp32, kBf16 };

// The algorithm kAuto resolves to for these channel counts.
ConvAlgo ResolveConvAlgo(ConvAlgo algo, int64_t C, int64_t OC);

template <typename T>
void conv3x3_forward(T* out,           // (B,H,W,OC)
                     const T* inp,     // (B,H,W,C)
                     const T* weight,  // (OC,C,3,3)
                     const T* bias,    // (OC)
                     int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC,
                     ConvAlgo algo = ConvAlgo::kAuto, Compute compute = Compute::kFp32);
template <typename T>
void conv3x3_backward(T* dinp,          // (B,H,W,C)
                      T* dweight,       // (OC,C,3,3)
                      T* dbias,         // (OC)
                      const T* dout,    // (B,H,W,OC)
                      const T* inp,     // (B,H,W,C)
                      const T* weight,  // (OC,C,3,3)
                      int64_t B, int64_t H, int64_t W, int64_t C, int64_t OC,
                      ConvAlgo algo = ConvAlgo::kAuto, Compute compute = Compute::kFp32);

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
