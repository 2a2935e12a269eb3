// Exact resume needs a model whose outputs depend only on its weights and inputs, not on
// where its buffers happen to lie or which calls came before (Eigen's vectorised reductions
// peel to aligned addresses; the model therefore aligns its activation buffers).
#include <gtest/gtest.h>

#include <cstdlib>

#include "common/nn/tensor.hpp"
#include "common/model/model.hpp"
#include "tests/checkpoint_resume/test_util.hpp"

namespace srmt::model {
namespace {

using srmt::testing::SameBytes;

// Outputs of a fresh model (seed 5) on fixed inputs of `rows` rows, after `warm` calls on
// other inputs and `shift` live heap blocks of assorted sizes.
std::vector<float> Infer(int64_t rows, int warm, int shift) {
  std::vector<void*> junk;
  for (int i = 0; i < shift; ++i) junk.push_back(std::malloc(size_t(16 + 16 * i)));
  SrmtModel<float> m(srmt::testing::TinyModel());
  m.InitWeights(5);
  const int64_t H = 16, L = 3, A = 2;
  auto call = [&](float bias) {
    std::vector<float> obs(size_t(rows * 75)), mem(size_t(rows * H)), hist(size_t(rows * L * H));
    for (size_t i = 0; i < obs.size(); ++i) obs[i] = float((i * 7) % 3 == 0) + bias;
    for (size_t i = 0; i < mem.size(); ++i) mem[i] = 0.01f * float(i % 13) - 0.05f + bias;
    for (size_t i = 0; i < hist.size(); ++i) hist[i] = 0.02f * float(i % 11) - 0.1f + bias;
    std::vector<uint8_t> first(size_t(rows), 0);
    first[0] = 1;
    std::vector<int32_t> group(static_cast<size_t>(rows));
    for (int64_t r = 0; r < rows; ++r) group[size_t(r)] = int32_t(r / A);
    StepBatch<float> b{rows,       obs.data(), mem.data(), hist.data(), first.data(),
                       mem.data(), rows / A,   A,          group.data()};
    std::vector<float> out(size_t(rows * 5)), value(static_cast<size_t>(rows)),
        nm(size_t(rows * H)), enc(size_t(rows * H));
    m.Infer(b, {out.data(), value.data(), nm.data(), enc.data()});
    out.insert(out.end(), nm.begin(), nm.end());
    out.insert(out.end(), value.begin(), value.end());
    return out;
  };
  for (int i = 0; i < warm; ++i) call(0.3f * float(i + 1));
  std::vector<float> out = call(0.0f);
  for (void* p : junk) std::free(p);
  return out;
}

TEST(ModelDeterminism, OutputsIndependentOfHeapLayoutAndCallHistory) {
  for (int64_t rows : {4, 6, 64}) {
    const std::vector<float> ref = Infer(rows, 0, 0);
    for (int warm = 0; warm < 3; ++warm)
      for (int shift = 0; shift < 5; ++shift)
        EXPECT_TRUE(SameBytes(ref, Infer(rows, warm, shift)))
            << rows << " rows, " << warm << " earlier calls, " << shift << " heap blocks";
  }
}

// Parameter gradients of one TrainStep (fixed cotangents) of a fresh model (seed 5) after
// `shift` live heap blocks of assorted sizes, on 1 or 2 threads: the model's parameter and
// gradient vectors, the workers' buffers and the inputs then lie at other addresses.
std::vector<float> Grads(int64_t rows, int shift, int threads) {
  std::vector<void*> junk;
  for (int i = 0; i < shift; ++i) junk.push_back(std::malloc(size_t(16 + 16 * i)));
  SrmtModel<float> m(srmt::testing::TinyModel());
  m.InitWeights(5);
  const int64_t H = 16, L = 3, A = 2, NA = 5;
  std::vector<float> obs(size_t(rows * 75)), mem(size_t(rows * H)), hist(size_t(rows * L * H));
  for (size_t i = 0; i < obs.size(); ++i) obs[i] = float((i * 7) % 3 == 0);
  for (size_t i = 0; i < mem.size(); ++i) mem[i] = 0.01f * float(i % 13) - 0.05f;
  for (size_t i = 0; i < hist.size(); ++i) hist[i] = 0.02f * float(i % 11) - 0.1f;
  std::vector<uint8_t> first(size_t(rows), 0);
  first[0] = 1;
  std::vector<int32_t> group(static_cast<size_t>(rows));
  for (int64_t r = 0; r < rows; ++r) group[size_t(r)] = int32_t(r / A);
  StepBatch<float> b{rows,       obs.data(), mem.data(), hist.data(), first.data(),
                     mem.data(), rows / A,   A,          group.data()};
  nn::SetNumThreads(threads);
  m.ZeroGrads();
  m.TrainStep(
      b,
      [&](int64_t r0, int64_t n, const float* logits, const float* value, float* d_logits,
          float* d_value) {
        for (int64_t i = 0; i < n * NA; ++i)
          d_logits[i] = 0.1f * logits[i] - 0.01f * float((r0 * NA + i) % 7);
        for (int64_t i = 0; i < n; ++i) d_value[i] = value[i] - 0.5f;
      },
      false, nullptr, 0);
  nn::SetNumThreads(1);  // the default
  std::vector<float> g = m.grads();
  for (void* p : junk) std::free(p);
  return g;
}

TEST(ModelDeterminism, GradientsIndependentOfHeapLayout) {
  for (int threads : {1, 2}) {
    for (int64_t rows : {4, 6, 64}) {
      const std::vector<float> ref = Grads(rows, 0, threads);
      for (int shift = 1; shift < 6; ++shift)
        EXPECT_TRUE(SameBytes(ref, Grads(rows, shift, threads)))
            << rows << " rows, " << threads << " threads, " << shift << " heap blocks";
    }
  }
}

}  // namespace
}  // namespace srmt::model
