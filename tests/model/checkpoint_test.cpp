// Checkpoints round-trip bit-exactly; truncated, mismatched or foreign files are refused.
#include "common/model/checkpoint.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/util/check.hpp"

namespace srmt::model {
namespace {

namespace st = srmt::safetensors;

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()))).string();
}

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const util::CheckError& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, RoundTripIsBitExactForEveryCore) {
  for (CoreKind core :
       {CoreKind::kSrmt, CoreKind::kRmt, CoreKind::kAttention, CoreKind::kEmpty, CoreKind::kGru}) {
    SrmtModel<float> m(Preset("bottleneck", core));
    m.InitWeights(5);
    const std::string p = TempPath("ckpt_rt");
    SaveCheckpoint(m, p);
    SrmtModel<float> back = LoadCheckpoint<float>(p);
    EXPECT_EQ(back.config().ToJson(), m.config().ToJson());
    ASSERT_EQ(back.params().size(), m.params().size());
    EXPECT_EQ(std::memcmp(back.params().data(), m.params().data(), m.params().size() * 4), 0);
    // Saving again gives the same bytes.
    const std::string p2 = TempPath("ckpt_rt2");
    SaveCheckpoint(back, p2);
    std::ifstream a(p, std::ios::binary), b(p2, std::ios::binary);
    std::string sa((std::istreambuf_iterator<char>(a)), {}),
        sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(sa, sb);
    std::filesystem::remove(p);
    std::filesystem::remove(p2);
  }
}

TEST(Checkpoint, TruncatedFileIsRefused) {
  SrmtModel<float> m(Preset("bottleneck"));
  m.InitWeights(1);
  const std::string p = TempPath("ckpt_trunc");
  SaveCheckpoint(m, p);
  std::filesystem::resize_file(p, std::filesystem::file_size(p) - 100);
  EXPECT_NE(ErrorOf([&] { LoadCheckpoint<float>(p); }).find("truncated"), std::string::npos);
  std::filesystem::remove(p);
}

// Weights that are NaN or infinite (a run that diverged) are refused where they load, naming
// the tensor, not used without a word.
TEST(Checkpoint, NonFiniteWeightsAreRefused) {
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity()}) {
    SrmtModel<float> m(Preset("bottleneck", CoreKind::kSrmt));
    m.InitWeights(3);
    m.params()[m.params().size() / 2] = bad;
    const std::string p = TempPath("ckpt_nan");
    SaveCheckpoint(m, p);
    try {
      LoadCheckpoint<float>(p);
      ADD_FAILURE() << "loaded weights holding " << bad;
    } catch (const util::CheckError& e) {
      EXPECT_NE(std::string(e.what()).find("weights must be finite"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("tensor '"), std::string::npos) << e.what();
    }
    std::filesystem::remove(p);
  }
}

// A finite but absurd weight (3e38 once loaded and gave NaN logits, exit 0) is refused too;
// the largest allowed, kMaxAbsWeight, loads.
TEST(Checkpoint, WeightsBeyondTheMagnitudeBoundAreRefused) {
  SrmtModel<float> m(Preset("bottleneck", CoreKind::kSrmt));
  m.InitWeights(3);
  const std::string p = TempPath("ckpt_huge");
  m.params()[7] = kMaxAbsWeight;
  SaveCheckpoint(m, p);
  EXPECT_NO_THROW(LoadCheckpoint<float>(p));
  m.params()[7] = 3e38f;
  SaveCheckpoint(m, p);
  try {
    LoadCheckpoint<float>(p);
    ADD_FAILURE() << "loaded a weight of 3e38";
  } catch (const util::CheckError& e) {
    EXPECT_NE(std::string(e.what()).find("element 7 is 3e+38: weights beyond +-1e+06 are refused"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(p);
}

// A checkpoint whose metadata claims a huge model (hidden_size 4096 over a Bottleneck model's
// tensors) is refused before the model is allocated, at once.
TEST(Checkpoint, MetadataClaimingAHugeModelIsRefusedBeforeAllocating) {
  SrmtModel<float> m(Preset("bottleneck", CoreKind::kSrmt));
  m.InitWeights(1);
  const std::string p = TempPath("ckpt_huge");
  SaveCheckpoint(m, p);
  st::File f = st::File::Read(p);
  std::vector<st::TensorRef> refs;
  for (const auto& [name, t] : f.tensors()) {
    refs.push_back({name, t.dtype, t.shape, t.data.data()});
  }
  ModelConfig huge = m.config();
  huge.hidden_size = 4096;
  huge.num_filters = 512;
  st::Write(p + ".huge", refs, {{kConfigKey, huge.ToJson()}});
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = ErrorOf([&] { LoadCheckpoint<float>(p + ".huge"); });
  EXPECT_NE(e.find("its metadata's model has"), std::string::npos) << e;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  std::filesystem::remove(p);
  std::filesystem::remove(p + ".huge");
}

TEST(Checkpoint, MismatchedNamesShapesDtypesAndConfigAreRefused) {
  SrmtModel<float> m(Preset("bottleneck"));
  m.InitWeights(1);
  std::vector<float> buf(m.params().begin(), m.params().end());
  std::vector<double> dbl(m.params().begin(), m.params().end());
  auto write = [&](const std::function<void(std::vector<st::TensorRef>&)>& edit) {
    std::vector<st::TensorRef> refs;
    for (const auto& t : m.layout().tensors())
      refs.push_back({t.name, st::Dtype::kF32, t.shape, buf.data() + t.offset});
    edit(refs);
    const std::string p = TempPath("ckpt_bad");
    st::Write(p, refs, {{kConfigKey, m.config().ToJson()}});
    return p;
  };
  std::string p = write([](auto& r) { r.erase(r.begin() + 2); });
  EXPECT_NE(ErrorOf([&] { LoadCheckpoint<float>(p); }).find("lacks tensor"), std::string::npos);
  p = write([](auto& r) { r[0].shape[0] = 4; });
  EXPECT_NE(ErrorOf([&] { LoadCheckpoint<float>(p); }).find("has shape"), std::string::npos);
  p = write([&](auto& r) {
    r[1].dtype = st::Dtype::kF64;
    r[1].data = dbl.data() + m.layout().tensors()[1].offset;
  });
  EXPECT_NE(ErrorOf([&] { LoadCheckpoint<float>(p); }).find("dtype F64"), std::string::npos);
  p = write([&](auto& r) { r.push_back({"extra.weight", st::Dtype::kF32, {1}, buf.data()}); });
  EXPECT_NE(ErrorOf([&] { LoadCheckpoint<float>(p); }).find("unexpected tensor 'extra.weight'"),
            std::string::npos);
  // GPT-2's constant mask buffers are tolerated.
  p = write([&](auto& r) {
    r.push_back({"core.core_transformer.attn.bias", st::Dtype::kF32, {1}, buf.data()});
  });
  EXPECT_EQ(ErrorOf([&] { LoadCheckpoint<float>(p); }), "");
  // A GRU model cannot load SRMT weights.
  const st::File f = st::File::Read(p);
  SrmtModel<float> gru(Preset("bottleneck", CoreKind::kGru));
  EXPECT_NE(ErrorOf([&] { LoadParams(f, p, gru); }).find("lacks tensor 'core.core.weight_ih_l0'"),
            std::string::npos);
  // No config in the metadata.
  std::vector<st::TensorRef> none;
  st::Write(p, none, {});
  EXPECT_NE(ErrorOf([&] { LoadCheckpoint<float>(p); }).find(kConfigKey), std::string::npos);
  std::filesystem::remove(p);
}

TEST(Config, JsonRoundTripAndBadKeysNamed) {
  ModelConfig c = Preset("lifelong", CoreKind::kRmt);
  c.dropout = 0.05;
  EXPECT_EQ(ModelConfig::FromJson(c.ToJson()).ToJson(), c.ToJson());
  EXPECT_NE(ErrorOf([] { ModelConfig::FromJson("{\"hidden_sise\": 3}"); }).find("hidden_sise"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ModelConfig::FromJson("{\"hidden_size\": 6, \"num_heads\": 4}");
            }).find("num_heads"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Preset("huge"); }).find("huge"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseCore("lstm"); }).find("lstm"), std::string::npos);
}

}  // namespace
}  // namespace srmt::model
