// Whole-model tests for every core: finite-difference gradients (double), inference/training
// API agreement, shared-memory grouping, first-step rule, dropout, parameter names.
#include "common/model/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "common/nn/tensor.hpp"
#include "tests/nn/gradcheck.hpp"

namespace srmt::model {
namespace {

using testing::Dot;
using testing::ExpectGradClose;
using testing::RandomVector;
using V = std::vector<double>;

ModelConfig TinyConfig(CoreKind core) {
  ModelConfig c;
  c.core = core;
  c.obs_size = 3;
  c.num_filters = 2;
  c.num_res_blocks = 2;
  c.hidden_size = 4;
  c.num_heads = 2;
  c.history_len = 2;
  c.num_actions = 5;
  c.max_position_embeddings = 7;
  c.dropout = 0.0;
  return c;
}

// Random inputs: 5 rows in 2 environments (shared memory of 3), row 1 on its first step.
struct Inputs {
  int64_t rows = 5, groups = 2, N = 3;
  V obs, memory, history, shared;
  std::vector<uint8_t> first = {0, 1, 0, 0, 0};
  std::vector<int32_t> group = {0, 0, 1, 1, 0};
  Inputs(const ModelConfig& c, std::mt19937_64& rng) {
    const int64_t H = c.hidden_size;
    obs = RandomVector(rows * c.obs_channels * c.obs_size * c.obs_size, rng);
    memory = RandomVector(rows * H, rng);
    history = RandomVector(rows * c.history_len * H, rng);
    shared = RandomVector(groups * N * H, rng);
  }
  StepBatch<double> Batch() const {
    StepBatch<double> b;
    b.rows = rows;
    b.obs = obs.data();
    b.memory = memory.data();
    b.history = history.data();
    b.first_step = first.data();
    b.shared_memory = shared.data();
    b.num_groups = groups;
    b.shared_size = N;
    b.group = group.data();
    return b;
  }
};

void Perturb(SrmtModel<double>& m, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, 0.3);
  for (double& p : m.params()) p += nd(rng);
}

class AllCores : public ::testing::TestWithParam<CoreKind> {};

TEST_P(AllCores, GradientsMatchFiniteDifferences) {
  const ModelConfig cfg = TinyConfig(GetParam());
  std::mt19937_64 rng(42);
  SrmtModel<double> model(cfg);
  model.InitWeights(7);
  Perturb(model, rng);
  Inputs in(cfg, rng);
  const int64_t R = in.rows, H = cfg.hidden_size, A = cfg.num_actions;
  V dl = RandomVector(R * A, rng), dv = RandomVector(R, rng), dm = RandomVector(R * H, rng);
  V logits(R * A), value(R), newmem(R * H), enc(R * H);
  auto loss = [&] {
    model.Forward(in.Batch(), {logits.data(), value.data(), newmem.data(), enc.data()}, false,
                  nullptr);
    return Dot(logits, dl) + Dot(value, dv) + Dot(newmem, dm);
  };
  loss();
  model.ZeroGrads();
  V gmem(in.memory.size(), 0), ghist(in.history.size(), 0), gshared(in.shared.size(), 0);
  model.Backward(in.Batch(), {dl.data(), dv.data(), dm.data()},
                 {gmem.data(), ghist.data(), gshared.data()});
  for (const nn::TensorInfo& t : model.layout().tensors()) {
    V x(model.params().begin() + t.offset, model.params().begin() + t.offset + t.numel);
    V g(model.grads().begin() + t.offset, model.grads().begin() + t.offset + t.numel);
    auto tloss = [&] {
      std::copy(x.begin(), x.end(), model.params().begin() + t.offset);
      return loss();
    };
    ExpectGradClose(t.name, tloss, x, g, 1e-6, 60);
    std::copy(x.begin(), x.end(), model.params().begin() + t.offset);
  }
  ExpectGradClose("memory", loss, in.memory, gmem);
  ExpectGradClose("history", loss, in.history, ghist);
  ExpectGradClose("shared_memory", loss, in.shared, gshared);
  // The first-step row's memory is unused.
  for (int64_t j = 0; j < H; ++j) EXPECT_EQ(gmem[1 * H + j], 0.0);
  if (!cfg.uses_shared_memory()) {
    for (double g : gshared) EXPECT_EQ(g, 0.0);
  }
}

TEST_P(AllCores, InferEqualsForwardAndTrainStepEqualsBackward) {
  const ModelConfig cfg = TinyConfig(GetParam());
  std::mt19937_64 rng(3);
  SrmtModel<double> model(cfg);
  model.InitWeights(11);
  Perturb(model, rng);
  Inputs in(cfg, rng);
  const int64_t R = in.rows, H = cfg.hidden_size, A = cfg.num_actions;
  V l1(R * A), v1(R), m1(R * H), e1(R * H), l2(R * A), v2(R), m2(R * H), e2(R * H);
  model.Infer(in.Batch(), {l1.data(), v1.data(), m1.data(), e1.data()});
  model.Forward(in.Batch(), {l2.data(), v2.data(), m2.data(), e2.data()}, false, nullptr);
  for (int64_t i = 0; i < R * A; ++i) EXPECT_NEAR(l1[i], l2[i], 1e-12);
  for (int64_t i = 0; i < R * H; ++i) EXPECT_NEAR(m1[i], m2[i], 1e-12);

  V dl = RandomVector(R * A, rng), dv = RandomVector(R, rng);
  model.ZeroGrads();
  model.Backward(in.Batch(), {dl.data(), dv.data(), nullptr});
  const V whole = model.grads();
  model.ZeroGrads();
  model.TrainStep(
      in.Batch(),
      [&](int64_t r0, int64_t n, const double* logits, const double*, double* d_logits,
          double* d_value) {
        for (int64_t i = 0; i < n * A; ++i) {
          EXPECT_NEAR(logits[i], l1[r0 * A + i], 1e-12);
          d_logits[i] = dl[r0 * A + i];
        }
        for (int64_t i = 0; i < n; ++i) d_value[i] = dv[r0 + i];
      },
      false, nullptr, 2);
  for (size_t i = 0; i < whole.size(); ++i) EXPECT_NEAR(model.grads()[i], whole[i], 1e-10) << i;
}

TEST_P(AllCores, GroupedSharedMemoryEqualsPerRowCopies) {
  const ModelConfig cfg = TinyConfig(GetParam());
  std::mt19937_64 rng(5);
  SrmtModel<double> model(cfg);
  model.InitWeights(13);
  Inputs in(cfg, rng);
  const int64_t R = in.rows, H = cfg.hidden_size, A = cfg.num_actions;
  V per_row(R * in.N * H);
  for (int64_t r = 0; r < R; ++r)
    std::copy_n(in.shared.data() + in.group[r] * in.N * H, in.N * H, per_row.data() + r * in.N * H);
  StepBatch<double> b2 = in.Batch();
  b2.shared_memory = per_row.data();
  b2.num_groups = R;
  b2.group = nullptr;
  V l1(R * A), l2(R * A), m1(R * H), m2(R * H);
  model.Infer(in.Batch(), {l1.data(), nullptr, m1.data(), nullptr});
  model.Infer(b2, {l2.data(), nullptr, m2.data(), nullptr});
  for (int64_t i = 0; i < R * A; ++i) EXPECT_NEAR(l1[i], l2[i], 1e-12);
  for (int64_t i = 0; i < R * H; ++i) EXPECT_NEAR(m1[i], m2[i], 1e-12);
}

TEST_P(AllCores, DropoutOnlyInTrainingAndGradientsFollowTheMask) {
  ModelConfig cfg = TinyConfig(GetParam());
  cfg.dropout = 0.2;
  std::mt19937_64 rng(9);
  SrmtModel<double> model(cfg);
  model.InitWeights(17);
  Perturb(model, rng);
  Inputs in(cfg, rng);
  const int64_t R = in.rows, A = cfg.num_actions;
  V li(R * A), lt(R * A), vv(R);
  model.Infer(in.Batch(), {li.data(), nullptr, nullptr, nullptr});
  V lf(R * A);
  model.Forward(in.Batch(), {lf.data(), nullptr, nullptr, nullptr}, false, nullptr);
  for (int64_t i = 0; i < R * A; ++i) EXPECT_NEAR(li[i], lf[i], 1e-12);
  V dl = RandomVector(R * A, rng);
  auto loss = [&] {
    std::mt19937_64 drop_rng(123);
    model.Forward(in.Batch(), {lt.data(), vv.data(), nullptr, nullptr}, true, &drop_rng);
    return Dot(lt, dl);
  };
  loss();
  if (cfg.transformer()) {
    double diff = 0;
    for (int64_t i = 0; i < R * A; ++i) diff += std::abs(lt[i] - li[i]);
    EXPECT_GT(diff, 1e-6) << "dropout changed nothing";
  }
  model.ZeroGrads();
  model.Backward(in.Batch(), {dl.data(), nullptr, nullptr});
  const nn::TensorInfo& t = model.layout().tensors()[0];  // encoder.conv_head.0.weight
  V x(model.params().begin() + t.offset, model.params().begin() + t.offset + t.numel);
  V g(model.grads().begin() + t.offset, model.grads().begin() + t.offset + t.numel);
  auto tloss = [&] {
    std::copy(x.begin(), x.end(), model.params().begin() + t.offset);
    return loss();
  };
  ExpectGradClose(t.name, tloss, x, g, 1e-6, 30);
}

INSTANTIATE_TEST_SUITE_P(Cores, AllCores,
                         ::testing::Values(CoreKind::kSrmt, CoreKind::kRmt, CoreKind::kAttention,
                                           CoreKind::kEmpty, CoreKind::kGru),
                         [](const ::testing::TestParamInfo<CoreKind>& p) {
                           return std::string(CoreName(p.param));
                         });

TEST(Layout, ReferenceStateDictNamesAndShapes) {
  SrmtModel<float> m(Preset("lifelong"));
  const nn::ParamLayout& l = m.layout();
  EXPECT_EQ(l.At("encoder.conv_head.0.weight").shape, (std::vector<int64_t>{64, 3, 3, 3}));
  EXPECT_EQ(l.At("encoder.conv_head.8.res_block_core.3.weight").shape,
            (std::vector<int64_t>{64, 64, 3, 3}));
  EXPECT_EQ(l.At("encoder.extra_linear.0.weight").shape, (std::vector<int64_t>{512, 64 * 11 * 11}));
  EXPECT_EQ(l.At("core.core_transformer.attn.c_attn.weight").shape,
            (std::vector<int64_t>{512, 1536}));
  EXPECT_EQ(l.At("core.core_transformer.crossattention.c_attn.weight").shape,
            (std::vector<int64_t>{512, 1024}));
  EXPECT_EQ(l.At("core.core_transformer.mlp.c_proj.weight").shape,
            (std::vector<int64_t>{2048, 512}));
  EXPECT_EQ(l.At("core.wpe.weight").shape, (std::vector<int64_t>{16384, 512}));
  EXPECT_EQ(l.At("core.mem_head.weight").shape, (std::vector<int64_t>{512, 512}));
  EXPECT_EQ(l.At("action_parameterization.distribution_linear.weight").shape,
            (std::vector<int64_t>{5, 512}));
  EXPECT_EQ(l.At("critic_linear.bias").shape, (std::vector<int64_t>{1}));
  EXPECT_EQ(l.Find("encoder.conv_head.9.res_block_core.1.weight"), nullptr);
  SrmtModel<float> att(Preset("bottleneck", CoreKind::kAttention));
  EXPECT_EQ(att.layout().Find("core.mem_head.weight"), nullptr);
  SrmtModel<float> gru(Preset("bottleneck", CoreKind::kGru));
  EXPECT_EQ(gru.layout().At("core.core.weight_ih_l0").shape, (std::vector<int64_t>{48, 16}));
  EXPECT_EQ(gru.layout().Find("core.wpe.weight"), nullptr);
  SrmtModel<float> empty(Preset("bottleneck", CoreKind::kEmpty));
  for (const auto& t : empty.layout().tensors()) EXPECT_NE(t.name.rfind("core.", 0), 0u);
}

}  // namespace
}  // namespace srmt::model

namespace srmt::model {
namespace {

TEST(Threads, TwoWorkersGiveTheSameOutputsAndGradients) {
  const ModelConfig cfg = TinyConfig(CoreKind::kSrmt);
  std::mt19937_64 rng(21);
  SrmtModel<double> model(cfg);
  model.InitWeights(3);
  Perturb(model, rng);
  Inputs in(cfg, rng);
  const int64_t R = in.rows, A = cfg.num_actions, H = cfg.hidden_size;
  V dl = RandomVector(R * A, rng), dm = RandomVector(R * H, rng);
  V l1(R * A), l2(R * A), gs1(in.shared.size(), 0), gs2(in.shared.size(), 0);
  auto run = [&](int threads, V& logits, V& gshared) {
    nn::SetNumThreads(threads);
    model.Forward(in.Batch(), {logits.data(), nullptr, nullptr, nullptr}, false, nullptr);
    model.ZeroGrads();
    model.Backward(in.Batch(), {dl.data(), nullptr, dm.data()}, {nullptr, nullptr, gshared.data()});
    nn::SetNumThreads(1);
    return model.grads();
  };
  const V g1 = run(1, l1, gs1);
  const V g2 = run(2, l2, gs2);
  for (int64_t i = 0; i < R * A; ++i) EXPECT_NEAR(l1[i], l2[i], 1e-12);
  for (size_t i = 0; i < g1.size(); ++i) EXPECT_NEAR(g1[i], g2[i], 1e-10) << i;
  for (size_t i = 0; i < gs1.size(); ++i) EXPECT_NEAR(gs1[i], gs2[i], 1e-10) << i;
}

// A float model with model.compute=bf16 (Winograd products in bf16) against the same model in
// fp32, relative L2 errors: logits within 5e-3 (measured 8e-4), all parameter gradients within
// 0.1 (2.7e-2) and each tensor's within 0.2 (the convolutions', 6-9e-2). The gradients' error
// is mostly ReLU flips, not rounding: bf16 moves pre-activations by about 4e-3 of their scale
// (the convolution's own test), which puts a fraction of a percent of the units near zero on
// the other side of the kink, and each flip moves a gradient entry by its whole size. Whether
// that costs learning is what the learning tests (tests/learner/trainer) check. Outputs are
// not equal (bf16 did compute). The
// config keeps the choice through its JSON, which for fp32 has no `compute` key.
TEST(Compute, Bf16ModelIsWithinItsToleranceOfFp32) {
  ModelConfig cfg = TinyConfig(CoreKind::kSrmt);
  cfg.obs_size = 7;
  cfg.num_filters = 16;
  cfg.hidden_size = 16;
  std::mt19937_64 rng(23);
  Inputs in(cfg, rng);
  auto to_f = [](const V& v) { return std::vector<float>(v.begin(), v.end()); };
  const std::vector<float> obs = to_f(in.obs), mem = to_f(in.memory), hist = to_f(in.history),
                           shared = to_f(in.shared);
  const int64_t R = in.rows, A = cfg.num_actions;
  const std::vector<float> dl = to_f(RandomVector(R * A, rng));
  auto run = [&](nn::Compute compute, std::vector<float>& logits) {
    ModelConfig c = cfg;
    c.compute = compute;
    SrmtModel<float> model(c);
    model.InitWeights(3);
    StepBatch<float> b;
    b.rows = R;
    b.obs = obs.data();
    b.memory = mem.data();
    b.history = hist.data();
    b.first_step = in.first.data();
    b.shared_memory = shared.data();
    b.num_groups = in.groups;
    b.shared_size = in.N;
    b.group = in.group.data();
    logits.assign(R * A, 0.f);
    model.Forward(b, {logits.data(), nullptr, nullptr, nullptr}, false, nullptr);
    model.ZeroGrads();
    model.Backward(b, {dl.data(), nullptr, nullptr}, {nullptr, nullptr, nullptr});
    return model.grads();
  };
  std::vector<float> l32, l16;
  const std::vector<float> g32 = run(nn::Compute::kFp32, l32), g16 = run(nn::Compute::kBf16, l16);
  // Relative L2 error: a ReLU input near zero may land on the other side in bf16 (its rounding
  // is 2^-9), which moves single gradient entries by their whole size, but not the norm.
  auto rel = [](const std::vector<float>& a, const std::vector<float>& b) {
    double err = 0, norm = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      err += double(a[i] - b[i]) * double(a[i] - b[i]);
      norm += double(b[i]) * double(b[i]);
    }
    return std::sqrt(err / norm);
  };
  std::printf("bf16 vs fp32, relative L2: logits %.2e, gradients %.2e\n", rel(l16, l32),
              rel(g16, g32));
  // Worst tensor: the convolutions' weight gradients (ReLU flips reach them all).
  const nn::ParamLayout layout = LayoutOf(cfg);
  double worst = 0;
  std::string worst_name;
  for (const nn::TensorInfo& t : layout.tensors()) {
    const std::vector<float> a(g16.begin() + t.offset, g16.begin() + t.offset + t.numel),
        b(g32.begin() + t.offset, g32.begin() + t.offset + t.numel);
    double norm = 0;
    for (float x : b) norm += double(x) * x;
    if (norm > 0 && rel(a, b) > worst) {
      worst = rel(a, b);
      worst_name = t.name;
    }
  }
  std::printf("worst tensor %s: %.2e\n", worst_name.c_str(), worst);
  EXPECT_LT(rel(l16, l32), 5e-3);
  EXPECT_LT(rel(g16, g32), 0.1);
  EXPECT_LT(worst, 0.2);
  EXPECT_GT(rel(l16, l32), 0.0);

  cfg.compute = nn::Compute::kBf16;
  EXPECT_EQ(ModelConfig::FromJson(cfg.ToJson()).compute, nn::Compute::kBf16);
  cfg.compute = nn::Compute::kFp32;
  EXPECT_EQ(cfg.ToJson().find("compute"), std::string::npos);
  try {
    ModelConfig::FromJson("{\"compute\": \"fp16\"}");
    ADD_FAILURE() << "fp16 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("fp16"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace srmt::model
