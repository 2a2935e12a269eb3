// init / forward / vjp: safetensors in, safetensors out.
#include "common/model/cli/commands.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/model/checkpoint.hpp"
#include "common/util/check.hpp"

namespace srmt::model::cli {

namespace st = srmt::safetensors;

namespace {

std::string ShapeStr(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

// Reads tensor `name` of `file`, checking dtype and shape (-1 matches any size).
template <typename T>
std::vector<T> ReadTensor(const st::File& file, const std::string& what, const std::string& name,
                          st::Dtype dtype, const std::vector<int64_t>& shape,
                          std::vector<int64_t>* actual = nullptr) {
  SRMT_CHECK(file.Has(name), "'{}' lacks tensor '{}' (expected shape {})", what, name,
             ShapeStr(shape));
  const st::Tensor& t = file.Get(name);
  SRMT_CHECK(t.dtype == dtype, "'{}': tensor '{}' has dtype {}, expected {}", what, name,
             st::DtypeName(t.dtype), st::DtypeName(dtype));
  bool ok = t.shape.size() == shape.size();
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || shape[i] == t.shape[i];
  SRMT_CHECK(ok, "'{}': tensor '{}' has shape {}, expected {}", what, name, ShapeStr(t.shape),
             ShapeStr(shape));
  if (actual) *actual = t.shape;
  return t.ToVector<T>();
}

struct LoadedInputs {
  int64_t B = 0, N = 0;
  std::vector<float> obs, memory, history, shared;
  std::vector<uint8_t> first;
  StepBatch<float> Batch() const {
    StepBatch<float> b;
    b.rows = B;
    b.obs = obs.data();
    b.memory = memory.data();
    b.history = history.data();
    b.first_step = first.data();
    b.shared_memory = shared.data();
    b.num_groups = B;
    b.shared_size = N;
    return b;
  }
};

LoadedInputs ReadInputs(const ModelConfig& c, const std::string& path) {
  const st::File f = st::File::Read(path);
  LoadedInputs in;
  std::vector<int64_t> shape;
  const int64_t m = c.obs_size, H = c.hidden_size, L = c.history_len;
  in.obs = ReadTensor<float>(f, path, "obs", st::Dtype::kF32, {-1, c.obs_channels, m, m}, &shape);
  in.B = shape[0];
  in.memory = ReadTensor<float>(f, path, "memory", st::Dtype::kF32, {in.B, H});
  in.history = ReadTensor<float>(f, path, "history", st::Dtype::kF32, {in.B, L, H});
  in.shared = ReadTensor<float>(f, path, "shared_memory", st::Dtype::kF32, {in.B, -1, H}, &shape);
  in.N = shape[1];
  in.first = ReadTensor<uint8_t>(f, path, "first_step", st::Dtype::kU8, {in.B});
  return in;
}

}  // namespace

void RunInit(const InitOptions& o) {
  SRMT_CHECK(!o.out.empty(), "init: --out is required");
  ModelConfig cfg = Preset(o.preset, ParseCore(o.core));
  if (!o.config_json.empty()) {
    nlohmann::json base = nlohmann::json::parse(cfg.ToJson());
    nlohmann::json over;
    try {
      over = nlohmann::json::parse(o.config_json);
    } catch (const nlohmann::json::exception& e) {
      SRMT_CHECK(false, "init: --config is not valid JSON: {}", e.what());
    }
    SRMT_CHECK(over.is_object(), "init: --config must be a JSON object");
    base.update(over);
    cfg = ModelConfig::FromJson(base.dump());
  }
  SrmtModel<float> model(cfg);
  model.InitWeights(o.seed);
  SaveCheckpoint(model, o.out, {{"seed", std::to_string(o.seed)}, {"preset", o.preset}});
  std::printf("wrote %s: %s preset, %s core, %zu parameters, seed %llu\n", o.out.c_str(),
              o.preset.c_str(), o.core.c_str(), model.params().size(),
              static_cast<unsigned long long>(o.seed));
}

void RunForward(const ForwardOptions& o) {
  SrmtModel<float> model = LoadCheckpoint<float>(o.weights);
  const ModelConfig& c = model.config();
  const LoadedInputs in = ReadInputs(c, o.inputs);
  const int64_t B = in.B, H = c.hidden_size, A = c.num_actions;
  std::vector<float> logits(B * A), value(B), newmem(B * H), enc(B * H);
  model.Infer(in.Batch(), {logits.data(), value.data(), newmem.data(), enc.data()});
  st::Write(o.out, {{"logits", st::Dtype::kF32, {B, A}, logits.data()},
                    {"value", st::Dtype::kF32, {B, 1}, value.data()},
                    {"new_memory", st::Dtype::kF32, {B, H}, newmem.data()},
                    {"encoding", st::Dtype::kF32, {B, H}, enc.data()}});
}

void RunVjp(const ForwardOptions& o) {
  SrmtModel<float> model = LoadCheckpoint<float>(o.weights);
  const ModelConfig& c = model.config();
  const LoadedInputs in = ReadInputs(c, o.inputs);
  const int64_t B = in.B, H = c.hidden_size, A = c.num_actions, L = c.history_len;
  const st::File cf = st::File::Read(o.cotangents);
  const std::vector<float> dl =
      ReadTensor<float>(cf, o.cotangents, "d_logits", st::Dtype::kF32, {B, A});
  const std::vector<float> dv =
      ReadTensor<float>(cf, o.cotangents, "d_value", st::Dtype::kF32, {B, 1});
  const std::vector<float> dm =
      ReadTensor<float>(cf, o.cotangents, "d_new_memory", st::Dtype::kF32, {B, H});
  std::vector<float> logits(B * A), value(B), newmem(B * H);
  model.Forward(in.Batch(), {logits.data(), value.data(), newmem.data(), nullptr}, false, nullptr);
  model.ZeroGrads();
  std::vector<float> gmem(B * H, 0.f), ghist(B * L * H, 0.f), gshared(in.shared.size(), 0.f);
  model.Backward(in.Batch(), {dl.data(), dv.data(), dm.data()},
                 {gmem.data(), ghist.data(), gshared.data()});
  std::vector<st::TensorRef> refs;
  std::vector<std::string> names;
  names.reserve(model.layout().tensors().size());
  for (const nn::TensorInfo& t : model.layout().tensors()) {
    names.push_back("grad." + t.name);
    refs.push_back({names.back(), st::Dtype::kF32, t.shape, model.grads().data() + t.offset});
  }
  refs.push_back({"grad.memory", st::Dtype::kF32, {B, H}, gmem.data()});
  refs.push_back({"grad.history", st::Dtype::kF32, {B, L, H}, ghist.data()});
  refs.push_back({"grad.shared_memory", st::Dtype::kF32, {B, in.N, H}, gshared.data()});
  st::Write(o.out, refs);
}

}  // namespace srmt::model::cli
