// Finite-difference checks (double) of every nn layer's backward, and forward spot checks.
#include "common/nn/layers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <thread>

#include "common/nn/attention.hpp"
#include "common/nn/conv.hpp"
#include "common/nn/gemm.hpp"
#include "common/nn/params.hpp"
#include "common/nn/tensor.hpp"
#include "tests/nn/gradcheck.hpp"

namespace srmt::nn {
namespace {

using testing::Dot;
using testing::ExpectGradClose;
using testing::RandomVector;
using V = std::vector<double>;

TEST(Linear, GradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(1);
  const int64_t N = 5, C = 4, OC = 3;
  V x = RandomVector(N * C, rng), w = RandomVector(OC * C, rng), b = RandomVector(OC, rng);
  V cot = RandomVector(N * OC, rng), out(N * OC);
  auto loss = [&] {
    linear_forward(out.data(), x.data(), w.data(), b.data(), N, C, OC);
    return Dot(out, cot);
  };
  V dx(N * C, 0), dw(OC * C, 0), db(OC, 0);
  linear_backward(dx.data(), dw.data(), db.data(), cot.data(), x.data(), w.data(), N, C, OC);
  ExpectGradClose("dx", loss, x, dx);
  ExpectGradClose("dw", loss, w, dw);
  ExpectGradClose("db", loss, b, db);
}

TEST(Conv1D, GradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(2);
  const int64_t N = 4, C = 3, OC = 6;
  V x = RandomVector(N * C, rng), w = RandomVector(C * OC, rng), b = RandomVector(OC, rng);
  V cot = RandomVector(N * OC, rng), out(N * OC);
  auto loss = [&] {
    conv1d_forward(out.data(), x.data(), w.data(), b.data(), N, C, OC);
    return Dot(out, cot);
  };
  V dx(N * C, 0), dw(C * OC, 0), db(OC, 0);
  conv1d_backward(dx.data(), dw.data(), db.data(), cot.data(), x.data(), w.data(), N, C, OC);
  ExpectGradClose("dx", loss, x, dx);
  ExpectGradClose("dw", loss, w, dw);
  ExpectGradClose("db", loss, b, db);
  // Conv1D is x W + b with W (C,OC).
  conv1d_forward(out.data(), x.data(), w.data(), b.data(), N, C, OC);
  double e = b[2];
  for (int64_t c = 0; c < C; ++c) e += x[1 * C + c] * w[c * OC + 2];
  EXPECT_NEAR(out[1 * OC + 2], e, 1e-12);
}

TEST(Pointwise, ReluGeluGradients) {
  std::mt19937_64 rng(3);
  const int64_t n = 50;
  V x = RandomVector(n, rng), cot = RandomVector(n, rng), out(n);
  auto gelu_loss = [&] {
    gelu_forward(out.data(), x.data(), n);
    return Dot(out, cot);
  };
  V dx(n, 0);
  gelu_backward(dx.data(), cot.data(), x.data(), n);
  ExpectGradClose("gelu", gelu_loss, x, dx);
  // gelu_new(1) from its definition.
  double one = 1.0, g;
  gelu_forward(&g, &one, 1);
  EXPECT_NEAR(g, 0.5 * (1 + std::tanh(std::sqrt(2 / M_PI) * (1 + 0.044715))), 1e-12);

  auto relu_loss = [&] {
    relu_forward(out.data(), x.data(), n);
    return Dot(out, cot);
  };
  relu_loss();
  V rx(n, 0);
  relu_backward(rx.data(), cot.data(), out.data(), n);
  ExpectGradClose("relu", relu_loss, x, rx);
}

// float gelu (vectorised exp in blocks of 16) against gelu_new's definition in double,
// relative to the value, over [-12, 12] including the negative tail where 1 + tanh cancels;
// and every value's bits independent of where it sits in the buffer.
TEST(Pointwise, FloatGeluMatchesItsDefinitionAndIgnoresPosition) {
  const int64_t n = 24001;
  std::vector<float> x(n), y(n), dx(n, 0.f), ones(n, 1.f);
  for (int64_t i = 0; i < n; ++i) x[i] = -12.f + 24.f * float(i) / float(n - 1);
  gelu_forward(y.data(), x.data(), n);
  gelu_backward(dx.data(), ones.data(), x.data(), n);
  const double c = std::sqrt(2 / M_PI);
  double worst = 0, worst_d = 0;
  for (int64_t i = 0; i < n; ++i) {
    // In double, with 0.5 (1 + tanh u) = 1 / (1 + e) and 0.5 (1 - tanh u) = e / (1 + e),
    // e = exp(-2u): written with tanh itself, double cancels too (below x = -7).
    const double v = x[i], u = c * (v + 0.044715 * v * v * v), e = std::exp(-2 * u);
    const double hp = 1 / (1 + e), hm = e / (1 + e);  // 0.5 (1 + t), 0.5 (1 - t)
    const double ref = v * hp;
    const double dref = hp + 2 * v * hp * hm * c * (1 + 3 * 0.044715 * v * v);
    // In ulp of the value, over the conditioning of exp(-2u) (a float's u is good to an ulp,
    // which exp magnifies |2u| times); the derivative also absolutely, as it crosses zero.
    const double ulp = std::numeric_limits<float>::epsilon(), cond = 1 + std::abs(2 * u);
    if (std::abs(ref) > 1e-30)
      worst = std::max(worst, std::abs(y[i] - ref) / std::abs(ref) / (ulp * cond));
    worst_d =
        std::max(worst_d, std::abs(dx[i] - dref) / std::max(1.0, std::abs(dref)) / (ulp * cond));
  }
  std::cout << "float gelu: worst error " << worst << " ulp x conditioning, derivative " << worst_d
            << "\n";
  EXPECT_LT(worst, 4);
  EXPECT_LT(worst_d, 4);
  for (int64_t off : {1, 5, 15, 16, 17}) {
    std::vector<float> x2(size_t(off), 0.5f), y2(size_t(off) + 100);
    x2.insert(x2.end(), x.begin() + 1000, x.begin() + 1100);
    gelu_forward(y2.data(), x2.data(), int64_t(x2.size()));
    for (int64_t i = 0; i < 100; ++i)
      ASSERT_EQ(y2[size_t(off + i)], y[size_t(1000 + i)]) << "offset " << off << " value " << i;
  }
}

TEST(LayerNorm, GradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(4);
  const int64_t N = 3, C = 7;
  V x = RandomVector(N * C, rng), w = RandomVector(C, rng), b = RandomVector(C, rng);
  V cot = RandomVector(N * C, rng), out(N * C), mean(N), rstd(N);
  auto loss = [&] {
    layernorm_forward(out.data(), mean.data(), rstd.data(), x.data(), w.data(), b.data(), N, C);
    return Dot(out, cot);
  };
  loss();
  V dx(N * C, 0), dw(C, 0), db(C, 0);
  layernorm_backward(dx.data(), dw.data(), db.data(), cot.data(), x.data(), w.data(), mean.data(),
                     rstd.data(), N, C);
  ExpectGradClose("dx", loss, x, dx);
  ExpectGradClose("dw", loss, w, dw);
  ExpectGradClose("db", loss, b, db);
}

TEST(Embedding, GradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(5);
  const int64_t V_ = 6, C = 3, N = 5;
  std::vector<int32_t> ids = {0, 2, 2, 5, 1};
  V table = RandomVector(V_ * C, rng), cot = RandomVector(N * C, rng), out(N * C);
  auto loss = [&] {
    embedding_forward(out.data(), ids.data(), table.data(), N, C);
    return Dot(out, cot);
  };
  V dt(V_ * C, 0);
  embedding_backward(dt.data(), cot.data(), ids.data(), N, C);
  ExpectGradClose("dtable", loss, table, dt);
}

TEST(Categorical, LogProbEntropyGradients) {
  std::mt19937_64 rng(6);
  const int64_t N = 4, A = 5;
  std::vector<int32_t> act = {0, 4, 2, 2};
  V logits = RandomVector(N * A, rng), clp = RandomVector(N, rng), cent = RandomVector(N, rng);
  V lp(N), ent(N);
  auto loss = [&] {
    categorical_forward(lp.data(), ent.data(), logits.data(), act.data(), N, A);
    return Dot(lp, clp) + Dot(ent, cent);
  };
  V dl(N * A, 0);
  categorical_backward(dl.data(), clp.data(), cent.data(), logits.data(), act.data(), N, A);
  ExpectGradClose("dlogits", loss, logits, dl);
  // Uniform logits: entropy log(A), log-prob -log(A).
  V u(A, 0.3);
  int32_t a0 = 1;
  double l1, e1;
  categorical_forward(&l1, &e1, u.data(), &a0, 1, A);
  EXPECT_NEAR(e1, std::log(5.0), 1e-12);
  EXPECT_NEAR(l1, -std::log(5.0), 1e-12);
}

TEST(Dropout, MaskScalesAndGradientsFollow) {
  std::mt19937_64 rng(7);
  const int64_t n = 10000;
  V x(n, 1.0), out(n), mask(n);
  dropout_forward(out.data(), mask.data(), x.data(), n, 0.1, rng);
  int64_t zeros = 0;
  for (int64_t i = 0; i < n; ++i) {
    if (out[i] == 0)
      ++zeros;
    else
      EXPECT_NEAR(out[i], 1.0 / 0.9, 1e-12);
  }
  EXPECT_NEAR(double(zeros) / n, 0.1, 0.02);
  V dx(n, 0), cot(n, 2.0);
  dropout_backward(dx.data(), cot.data(), mask.data(), n);
  for (int64_t i = 0; i < n; ++i) EXPECT_EQ(dx[i], 2.0 * mask[i]);
  // p = 0 is the identity.
  dropout_forward(out.data(), mask.data(), x.data(), n, 0.0, rng);
  for (int64_t i = 0; i < n; ++i) EXPECT_EQ(out[i], 1.0);
}

// Both algorithms against the direct convolution (the oracle) and finite differences, on
// shapes with even and odd sides (Winograd's 2x2 tiles then hang over the edge) and 1x1 maps.
struct ConvShape {
  ConvAlgo algo;
  int64_t B, H, W, C, OC;
};
class Conv3x3 : public ::testing::TestWithParam<ConvShape> {};

TEST_P(Conv3x3, MatchesDirectConvolutionAndGradients) {
  const auto [algo, B, H, W, C, OC] = GetParam();
  std::mt19937_64 rng(8);
  V x = RandomVector(B * C * H * W, rng), w = RandomVector(OC * C * 9, rng),
    b = RandomVector(OC, rng);
  V ref(B * OC * H * W), xl(B * H * W * C), out(B * H * W * OC), outc(B * OC * H * W);
  conv3x3_reference(ref.data(), x.data(), w.data(), b.data(), B, H, W, C, OC);
  nchw_to_nhwc(xl.data(), x.data(), B, C, H, W);
  conv3x3_forward(out.data(), xl.data(), w.data(), b.data(), B, H, W, C, OC, algo);
  nhwc_to_nchw(outc.data(), out.data(), B, OC, H, W);
  for (size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(outc[i], ref[i], 1e-12) << i;

  V cot = RandomVector(B * H * W * OC, rng);
  auto loss = [&] {
    conv3x3_forward(out.data(), xl.data(), w.data(), b.data(), B, H, W, C, OC, algo);
    return Dot(out, cot);
  };
  // Backward adds: start from non-zero gradients and check what was added.
  V dx0 = RandomVector(xl.size(), rng), dw0 = RandomVector(w.size(), rng),
    db0 = RandomVector(OC, rng);
  V dx = dx0, dw = dw0, db = db0;
  conv3x3_backward(dx.data(), dw.data(), db.data(), cot.data(), xl.data(), w.data(), B, H, W, C, OC,
                   algo);
  for (size_t i = 0; i < dx.size(); ++i) dx[i] -= dx0[i];
  for (size_t i = 0; i < dw.size(); ++i) dw[i] -= dw0[i];
  for (size_t i = 0; i < db.size(); ++i) db[i] -= db0[i];
  ExpectGradClose("dinp", loss, xl, dx);
  ExpectGradClose("dweight", loss, w, dw);
  ExpectGradClose("dbias", loss, b, db);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Conv3x3,
                         ::testing::Values(ConvShape{ConvAlgo::kIm2col, 2, 4, 5, 3, 4},
                                           ConvShape{ConvAlgo::kWinograd, 2, 4, 5, 3, 4},
                                           ConvShape{ConvAlgo::kWinograd, 3, 5, 5, 4, 2},
                                           ConvShape{ConvAlgo::kWinograd, 1, 1, 1, 2, 3},
                                           ConvShape{ConvAlgo::kWinograd, 2, 3, 2, 5, 5},
                                           ConvShape{ConvAlgo::kWinograd, 1, 11, 11, 6, 7}),
                         [](const ::testing::TestParamInfo<ConvShape>& i) {
                           const ConvShape& s = i.param;
                           return std::string(s.algo == ConvAlgo::kIm2col ? "im2col" : "winograd") +
                                  "_" + std::to_string(s.H) + "x" + std::to_string(s.W) + "_C" +
                                  std::to_string(s.C);
                         });

// Winograd in fp32 at the lifelong encoder's shape (11x11, 64 filters), against the direct
// convolution in double: its stated tolerance, 2e-6 of the output's scale (im2col's own error
// is checked beside it, as the yardstick). Blocks of images: B spans more than one.
TEST(Conv3x3Float, WinogradIsWithinItsToleranceAtTheLifelongShape) {
  std::mt19937_64 rng(21);
  const int64_t B = 12, H = 11, W = 11, C = 64, OC = 64;
  V x = RandomVector(B * C * H * W, rng), w = RandomVector(OC * C * 9, rng, 1.0 / 24),
    b = RandomVector(OC, rng, 0.1), cot = RandomVector(B * H * W * OC, rng);
  V xl(x.size());
  nchw_to_nhwc(xl.data(), x.data(), B, C, H, W);
  auto to_f = [](const V& v) { return std::vector<float>(v.begin(), v.end()); };
  const std::vector<float> xf = to_f(xl), wf = to_f(w), bf = to_f(b), cf = to_f(cot);
  V out(B * H * W * OC);
  conv3x3_forward(out.data(), xl.data(), w.data(), b.data(), B, H, W, C, OC, ConvAlgo::kIm2col);
  V dx(xl.size(), 0), dw(w.size(), 0), db(OC, 0);
  conv3x3_backward(dx.data(), dw.data(), db.data(), cot.data(), xl.data(), w.data(), B, H, W, C, OC,
                   ConvAlgo::kIm2col);
  auto rel = [](const std::vector<float>& got, const V& want) {
    double err = 0, scale = 0;
    for (size_t i = 0; i < want.size(); ++i) {
      err = std::max(err, std::abs(double(got[i]) - want[i]));
      scale = std::max(scale, std::abs(want[i]));
    }
    return err / scale;
  };
  for (ConvAlgo algo : {ConvAlgo::kIm2col, ConvAlgo::kWinograd}) {
    SCOPED_TRACE(algo == ConvAlgo::kIm2col ? "im2col" : "winograd");
    std::vector<float> o(out.size()), gx(dx.size(), 0), gw(dw.size(), 0), gb(OC, 0);
    conv3x3_forward(o.data(), xf.data(), wf.data(), bf.data(), B, H, W, C, OC, algo);
    conv3x3_backward(gx.data(), gw.data(), gb.data(), cf.data(), xf.data(), wf.data(), B, H, W, C,
                     OC, algo);
    EXPECT_LT(rel(o, out), 2e-6);
    EXPECT_LT(rel(gx, dx), 2e-6);
    EXPECT_LT(rel(gw, dw), 2e-6);
    EXPECT_LT(rel(gb, db), 2e-6);
  }
  EXPECT_EQ(ResolveConvAlgo(ConvAlgo::kAuto, 64, 64), ConvAlgo::kWinograd);
  EXPECT_EQ(ResolveConvAlgo(ConvAlgo::kAuto, 3, 64), ConvAlgo::kIm2col);
  EXPECT_EQ(ResolveConvAlgo(ConvAlgo::kAuto, 8, 8), ConvAlgo::kWinograd);
  EXPECT_EQ(ResolveConvAlgo(ConvAlgo::kAuto, 64, 4), ConvAlgo::kIm2col);
}

// bf16 products against the double direct convolution at the lifelong shape: their own
// tolerance (inputs, filters and cotangents rounded to 8-bit mantissas; fp32 sums), and the
// fp32 Winograd beside it. Both arithmetics give a row the bits it gets in any batch.
class Conv3x3Bf16 : public ::testing::TestWithParam<std::array<int64_t, 4>> {};

TEST_P(Conv3x3Bf16, IsWithinItsToleranceAndBatchIndependent) {
  std::mt19937_64 rng(22);
  const auto [B, H, C, OC] = GetParam();
  const int64_t W = H;
  V x = RandomVector(B * C * H * W, rng),
    w = RandomVector(OC * C * 9, rng, 1.0 / std::sqrt(9.0 * double(C))),
    b = RandomVector(OC, rng, 0.1), cot = RandomVector(B * H * W * OC, rng);
  V xl(x.size());
  nchw_to_nhwc(xl.data(), x.data(), B, C, H, W);
  auto to_f = [](const V& v) { return std::vector<float>(v.begin(), v.end()); };
  const std::vector<float> xf = to_f(xl), wf = to_f(w), bf = to_f(b), cf = to_f(cot);
  V out(B * H * W * OC), dx(xl.size(), 0), dw(w.size(), 0), db(OC, 0);
  conv3x3_forward(out.data(), xl.data(), w.data(), b.data(), B, H, W, C, OC, ConvAlgo::kIm2col);
  conv3x3_backward(dx.data(), dw.data(), db.data(), cot.data(), xl.data(), w.data(), B, H, W, C, OC,
                   ConvAlgo::kIm2col);
  auto rel = [](const float* got, const V& want, size_t n0, size_t n) {
    double err = 0, scale = 0;
    for (size_t i = n0; i < n0 + n; ++i) {
      err = std::max(err, std::abs(double(got[i - n0]) - want[i]));
      scale = std::max(scale, std::abs(want[i]));
    }
    return err / scale;
  };
  for (Compute compute : {Compute::kFp32, Compute::kBf16}) {
    const bool bf16 = compute == Compute::kBf16;
    SCOPED_TRACE(bf16 ? "bf16" : "fp32");
    const double tol = bf16 ? 1e-2 : 2e-6;  // bf16: 4-5e-3 measured
    std::vector<float> o(out.size()), gx(dx.size(), 0), gw(dw.size(), 0), gb(OC, 0);
    conv3x3_forward(o.data(), xf.data(), wf.data(), bf.data(), B, H, W, C, OC, ConvAlgo::kWinograd,
                    compute);
    conv3x3_backward(gx.data(), gw.data(), gb.data(), cf.data(), xf.data(), wf.data(), B, H, W, C,
                     OC, ConvAlgo::kWinograd, compute);
    std::printf("%s: fwd %.2e dinp %.2e dweight %.2e dbias %.2e\n", bf16 ? "bf16" : "fp32",
                rel(o.data(), out, 0, out.size()), rel(gx.data(), dx, 0, dx.size()),
                rel(gw.data(), dw, 0, dw.size()), rel(gb.data(), db, 0, db.size()));
    EXPECT_LT(rel(o.data(), out, 0, out.size()), tol);
    EXPECT_LT(rel(gx.data(), dx, 0, dx.size()), tol);
    EXPECT_LT(rel(gw.data(), dw, 0, dw.size()), tol);
    EXPECT_LT(rel(gb.data(), db, 0, db.size()), 2e-6);  // biases stay fp32
    if (bf16) {
      EXPECT_GT(rel(o.data(), out, 0, out.size()), 1e-5);  // bf16 did round
    }
    // Image 5 alone (and its input gradient) has the bits it had in the batch of 12.
    const int64_t px = H * W, img = 5;
    std::vector<float> o1(px * OC), g1(px * C, 0), gw1(dw.size(), 0);
    conv3x3_forward(o1.data(), xf.data() + img * px * C, wf.data(), bf.data(), 1, H, W, C, OC,
                    ConvAlgo::kWinograd, compute);
    conv3x3_backward(g1.data(), gw1.data(), static_cast<float*>(nullptr), cf.data() + img * px * OC,
                     xf.data() + img * px * C, wf.data(), 1, H, W, C, OC, ConvAlgo::kWinograd,
                     compute);
    for (int64_t i = 0; i < px * OC; ++i) ASSERT_EQ(o1[i], o[img * px * OC + i]) << i;
    for (int64_t i = 0; i < px * C; ++i) ASSERT_EQ(g1[i], gx[img * px * C + i]) << i;
  }
}

// The lifelong encoder's shape and the Bottleneck's (8 channels: scalar conversions, padded
// vectors).
INSTANTIATE_TEST_SUITE_P(Shapes, Conv3x3Bf16,
                         ::testing::Values(std::array<int64_t, 4>{12, 11, 64, 64},
                                           std::array<int64_t, 4>{40, 5, 8, 8}),
                         [](const ::testing::TestParamInfo<std::array<int64_t, 4>>& i) {
                           return std::to_string(i.param[1]) + "x" + std::to_string(i.param[1]) +
                                  "_C" + std::to_string(i.param[2]);
                         });

// gemm_nn against a plain triple loop, for a and for its transpose, overwriting and
// accumulating, on shapes that cross its row block (256) and depth block (512) and leave column
// tails; and a row computed alone has the bits it has in the full product.
TEST(GemmNN, MatchesPlainProductAndRowsAreBatchIndependent) {
  std::mt19937_64 rng(24);
  for (const auto [rows, K, cols] :
       {std::array<int64_t, 3>{1, 1, 1}, {7, 5, 17}, {13, 600, 70}, {300, 40, 33}, {6, 64, 64}}) {
    SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(K) + "x" + std::to_string(cols));
    const V a = RandomVector(rows * K, rng), b = RandomVector(K * cols, rng),
            c0 = RandomVector(rows * cols, rng);
    V at(K * rows);
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t k = 0; k < K; ++k) at[k * rows + r] = a[r * K + k];
    V want(rows * cols, 0.0);
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t j = 0; j < cols; ++j)
        for (int64_t k = 0; k < K; ++k) want[r * cols + j] += a[r * K + k] * b[k * cols + j];
    for (bool transposed : {false, true})
      for (bool acc : {false, true}) {
        V c = c0;
        if (transposed)
          gemm_nn(c.data(), cols, at.data(), 1, rows, b.data(), cols, rows, K, cols, acc);
        else
          gemm_nn(c.data(), cols, a.data(), K, 1, b.data(), cols, rows, K, cols, acc);
        for (int64_t i = 0; i < rows * cols; ++i)
          ASSERT_NEAR(c[i], want[i] + (acc ? c0[i] : 0.0), 1e-12 * (1 + K)) << i;
      }
    const std::vector<float> af(a.begin(), a.end()), bf(b.begin(), b.end());
    std::vector<float> all(rows * cols), one(cols);
    gemm_nn(all.data(), cols, af.data(), K, 1, bf.data(), cols, rows, K, cols, false);
    const int64_t r = rows / 2;
    gemm_nn(one.data(), cols, af.data() + r * K, K, 1, bf.data(), cols, 1, K, cols, false);
    for (int64_t j = 0; j < cols; ++j) ASSERT_EQ(one[j], all[r * cols + j]) << j;
  }
  // Outside a parallel region with 2 threads the row blocks run on both: the same bits.
  const int64_t rows = 600, K = 600, cols = 40;
  V a = RandomVector(rows * K, rng), b = RandomVector(K * cols, rng);
  const std::vector<float> af(a.begin(), a.end()), bf(b.begin(), b.end());
  std::vector<float> one_thread(rows * cols), two_threads(rows * cols);
  gemm_nn(one_thread.data(), cols, af.data(), K, 1, bf.data(), cols, rows, K, cols, false);
  SetNumThreads(2);
  gemm_nn(two_threads.data(), cols, af.data(), K, 1, bf.data(), cols, rows, K, cols, false);
  SetNumThreads(1);
  EXPECT_EQ(one_thread, two_threads);
}

TEST(Threads, ThreadCountScopeIsThisThreadsOnly) {
  SetNumThreads(1);
  {
    const ThreadCountScope scope(3);
    EXPECT_EQ(NumThreads(), 3);
    int other = 0;
    std::thread([&] { other = NumThreads(); }).join();
    EXPECT_EQ(other, 1);  // a thread started inside the scope keeps the process's count
    {
      const ThreadCountScope unchanged(0);
      EXPECT_EQ(NumThreads(), 3);
    }
    EXPECT_EQ(NumThreads(), 3);
  }
  EXPECT_EQ(NumThreads(), 1);
  SetNumThreads(2);
  EXPECT_EQ(NumThreads(), 2);
  SetNumThreads(1);
}

TEST(Attention, CausalSelfAttentionGradients) {
  std::mt19937_64 rng(9);
  const int64_t B = 2, T = 4, C = 6, NH = 2;
  V qkv = RandomVector(B * T * 3 * C, rng), cot = RandomVector(B * T * C, rng);
  V out(B * T * C), att(B * NH * T * T);
  std::vector<int32_t> pos = {0, 1, 2, 3};
  AttentionShape s{B, T, T, C, NH, 3 * C, T * 3 * C, 3 * C, T * 3 * C};
  auto loss = [&] {
    attention_forward<double>(out.data(), att.data(), nullptr, qkv.data(), qkv.data() + C,
                              qkv.data() + 2 * C, nullptr, pos.data(), s);
    return Dot(out, cot);
  };
  loss();
  // Causality: the first query sees only the first key, so its output is v_0.
  for (int64_t c = 0; c < C; ++c) EXPECT_NEAR(out[c], qkv[2 * C + c], 1e-12);
  V d(qkv.size(), 0);
  attention_backward<double>(d.data(), d.data() + C, d.data() + 2 * C, cot.data(), att.data(),
                             nullptr, qkv.data(), qkv.data() + C, qkv.data() + 2 * C, nullptr,
                             pos.data(), s);
  ExpectGradClose("dqkv", loss, qkv, d);
}

TEST(Attention, CrossAttentionToSharedSetsWithDropout) {
  std::mt19937_64 rng(10);
  const int64_t B = 3, Tq = 2, Nk = 5, C = 4, NH = 2, G = 2;
  V q = RandomVector(B * Tq * C, rng), kv = RandomVector(G * Nk * 2 * C, rng);
  V cot = RandomVector(B * Tq * C, rng), out(B * Tq * C), att(B * NH * Tq * Nk),
    mask(B * NH * Tq * Nk);
  std::vector<int32_t> set = {1, 0, 1};
  AttentionShape s{B, Tq, Nk, C, NH, C, Tq * C, 2 * C, Nk * 2 * C};
  std::mt19937_64 drop_rng(11);
  attention_forward<double>(out.data(), att.data(), mask.data(), q.data(), kv.data(), kv.data() + C,
                            set.data(), nullptr, s, 0.3, &drop_rng);
  auto loss = [&] {  // fixed mask, as in one training step
    attention_forward<double>(out.data(), att.data(), nullptr, q.data(), kv.data(), kv.data() + C,
                              set.data(), nullptr, s);
    // re-apply the stored dropout mask by recomputing with it
    V o2(out.size(), 0);
    const int64_t hs = C / NH;
    for (int64_t b = 0; b < B; ++b)
      for (int64_t h = 0; h < NH; ++h)
        for (int64_t i = 0; i < Tq; ++i)
          for (int64_t j = 0; j < Nk; ++j) {
            const int64_t a = ((b * NH + h) * Tq + i) * Nk + j;
            for (int64_t c = 0; c < hs; ++c)
              o2[(b * Tq + i) * C + h * hs + c] +=
                  att[a] * mask[a] * kv[(set[b] * Nk + j) * 2 * C + C + h * hs + c];
          }
    return Dot(o2, cot);
  };
  loss();
  V att_saved = att;
  V dq(q.size(), 0), dkv(kv.size(), 0);
  attention_backward<double>(dq.data(), dkv.data(), dkv.data() + C, cot.data(), att_saved.data(),
                             mask.data(), q.data(), kv.data(), kv.data() + C, set.data(), nullptr,
                             s);
  ExpectGradClose("dq", loss, q, dq);
  ExpectGradClose("dkv", loss, kv, dkv);
}

TEST(Adam, MatchesTorchFormulaAndSkipsInactiveTail) {
  std::vector<double> p = {1.0, -2.0, 3.0}, g = {0.5, -0.25, 0.0};
  Adam<double> adam(3);
  AdamConfig cfg;
  cfg.lr = 0.1;
  adam.Step(p.data(), g.data(), 2, cfg);
  // First step: m_hat = g, v_hat = g^2, update lr * g/(|g| + eps).
  EXPECT_NEAR(p[0], 1.0 - 0.1 * 0.5 / (0.5 + 1e-6), 1e-12);
  EXPECT_NEAR(p[1], -2.0 + 0.1 * 0.25 / (0.25 + 1e-6), 1e-12);
  EXPECT_EQ(p[2], 3.0);
  adam.Step(p.data(), g.data(), 2, cfg);
  const double m = 0.9 * 0.1 * 0.5 + 0.1 * 0.5, v = 0.999 * 0.001 * 0.25 + 0.001 * 0.25;
  const double upd = 0.1 / (1 - 0.81) * m / (std::sqrt(v) / std::sqrt(1 - 0.998001) + 1e-6);
  EXPECT_NEAR(p[0], 1.0 - 0.1 * 0.5 / (0.5 + 1e-6) - upd, 1e-12);
}

TEST(ClipGradNorm, ScalesOnlyAboveMax) {
  std::vector<double> g = {3.0, 4.0};
  EXPECT_NEAR(clip_grad_norm(g.data(), 2, 10.0), 5.0, 1e-12);
  EXPECT_EQ(g[0], 3.0);
  clip_grad_norm(g.data(), 2, 1.0);
  EXPECT_NEAR(std::hypot(g[0], g[1]), 1.0, 1e-5);
}

TEST(OrthogonalInit, RowsOrColumnsAreOrthonormalTimesGain) {
  std::mt19937_64 rng(12);
  for (auto [r, c] : {std::pair<int64_t, int64_t>{8, 3}, {3, 8}, {5, 5}}) {
    std::vector<double> w(r * c);
    orthogonal_init(w.data(), r, c, 2.0, rng);
    const int64_t k = std::min(r, c);
    for (int64_t a = 0; a < k; ++a)
      for (int64_t b = 0; b < k; ++b) {
        double s = 0;
        for (int64_t i = 0; i < std::max(r, c); ++i)
          s += r >= c ? w[i * c + a] * w[i * c + b] : w[a * c + i] * w[b * c + i];
        EXPECT_NEAR(s, a == b ? 4.0 : 0.0, 1e-10);
      }
  }
}

TEST(ParamLayout, OffsetsInOrderAndDuplicatesRefused) {
  ParamLayout l;
  EXPECT_EQ(l.Add("a", {2, 3}), 0);
  EXPECT_EQ(l.Add("b", {4}), 6);
  EXPECT_EQ(l.total(), 10);
  EXPECT_EQ(l.At("b").numel, 4);
  EXPECT_THROW(l.Add("a", {1}), std::exception);
  EXPECT_THROW(l.At("zz"), std::exception);
}

}  // namespace
}  // namespace srmt::nn
