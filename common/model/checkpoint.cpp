// Checkpoint save/load with name, shape and dtype checks.
#include "common/model/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "common/util/check.hpp"

namespace srmt::model {

namespace {

bool IsMaskBuffer(const std::string& name) {
  auto ends = [&](const std::string& s) {
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  return ends(".attn.bias") || ends(".attn.masked_bias") || ends(".crossattention.bias") ||
         ends(".crossattention.masked_bias");
}

std::string ShapeStr(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

}  // namespace

template <typename T>
void SaveCheckpoint(const SrmtModel<T>& model, const std::string& path,
                    const std::map<std::string, std::string>& extra) {
  std::vector<float> f32(model.params().begin(), model.params().end());
  std::vector<safetensors::TensorRef> refs;
  for (const nn::TensorInfo& t : model.layout().tensors())
    refs.push_back({t.name, safetensors::Dtype::kF32, t.shape, f32.data() + t.offset});
  std::map<std::string, std::string> meta = extra;
  meta[kConfigKey] = model.config().ToJson();
  meta[kFormatKey] = kFormat;
  safetensors::Write(path, refs, meta);
}

template <typename T>
void LoadParams(const safetensors::File& file, const std::string& what, SrmtModel<T>& model) {
  std::set<std::string> expected;
  for (const nn::TensorInfo& t : model.layout().tensors()) {
    expected.insert(t.name);
    SRMT_CHECK(file.Has(t.name),
               "checkpoint '{}' lacks tensor '{}' (shape {}) that a {} model needs", what, t.name,
               ShapeStr(t.shape), CoreName(model.config().core));
    const safetensors::Tensor& x = file.Get(t.name);
    SRMT_CHECK(x.dtype == safetensors::Dtype::kF32,
               "checkpoint '{}': tensor '{}' has dtype {}, expected F32", what, t.name,
               safetensors::DtypeName(x.dtype));
    SRMT_CHECK(x.shape == t.shape, "checkpoint '{}': tensor '{}' has shape {}, expected {}", what,
               t.name, ShapeStr(x.shape), ShapeStr(t.shape));
    const std::vector<float> v = x.ToVector<float>();
    const auto bad = std::find_if(v.begin(), v.end(), [](float w) { return !std::isfinite(w); });
    SRMT_CHECK(bad == v.end(),
               "checkpoint '{}': tensor '{}' element {} is {}: weights must be finite (a run "
               "that diverged? load an earlier checkpoint)",
               what, t.name, bad - v.begin(), *bad);
    const auto huge =
        std::find_if(v.begin(), v.end(), [](float w) { return std::fabs(w) > kMaxAbsWeight; });
    SRMT_CHECK(huge == v.end(),
               "checkpoint '{}': tensor '{}' element {} is {}: weights beyond +-{:g} are refused "
               "(they give non-finite outputs; a run that diverged?)",
               what, t.name, huge - v.begin(), *huge, double(kMaxAbsWeight));
    std::copy(v.begin(), v.end(), model.params().begin() + t.offset);
  }
  for (const auto& [name, t] : file.tensors()) {
    (void)t;
    SRMT_CHECK(expected.count(name) || IsMaskBuffer(name),
               "checkpoint '{}' has unexpected tensor '{}' for a {} model", what, name,
               CoreName(model.config().core));
  }
}

template <typename T>
SrmtModel<T> LoadCheckpoint(const std::string& path) {
  const safetensors::File file = safetensors::File::Read(path);
  auto it = file.metadata().find(kConfigKey);
  SRMT_CHECK(it != file.metadata().end(), "checkpoint '{}' has no '{}' in its metadata", path,
             kConfigKey);
  const ModelConfig config = ModelConfig::FromJson(it->second);
  // Before allocating the model: a metadata that claims a model far larger than the file's data
  // is refused at once, not after gigabytes of zeros (the tensors are checked one by one below,
  // with the exact messages; this only bounds the allocation).
  const nn::ParamLayout layout = LayoutOf(config);
  uint64_t data_bytes = 0;
  for (const auto& [name, t] : file.tensors()) data_bytes += t.data.size();
  SRMT_CHECK(uint64_t(layout.total()) * sizeof(float) <= 2 * data_bytes + (uint64_t(1) << 20),
             "checkpoint '{}': its metadata's model has {} parameters ({} bytes as F32), the "
             "file holds {} bytes of tensors",
             path, layout.total(), uint64_t(layout.total()) * sizeof(float), data_bytes);
  SrmtModel<T> model(config);
  LoadParams(file, path, model);
  return model;
}

template <typename T>
std::vector<T> LoadParamsFor(const std::string& path, const ModelConfig& expected,
                             const std::string& what) {
  SrmtModel<T> model = LoadCheckpoint<T>(path);
  // Compared as parsed JSON: the same keys and values whatever their order.
  const nlohmann::json have = nlohmann::json::parse(model.config().ToJson());
  const nlohmann::json want = nlohmann::json::parse(expected.ToJson());
  if (have != want) {
    throw std::invalid_argument(fmt::format("{} {}: its model {} is not the config's model {}",
                                            what, path, have.dump(), want.dump()));
  }
  return std::move(model.params());
}

template void SaveCheckpoint<float>(const SrmtModel<float>&, const std::string&,
                                    const std::map<std::string, std::string>&);
template void SaveCheckpoint<double>(const SrmtModel<double>&, const std::string&,
                                     const std::map<std::string, std::string>&);
template void LoadParams<float>(const safetensors::File&, const std::string&, SrmtModel<float>&);
template void LoadParams<double>(const safetensors::File&, const std::string&, SrmtModel<double>&);
template SrmtModel<float> LoadCheckpoint<float>(const std::string&);
template SrmtModel<double> LoadCheckpoint<double>(const std::string&);
template std::vector<float> LoadParamsFor<float>(const std::string&, const ModelConfig&,
                                                 const std::string&);
template std::vector<double> LoadParamsFor<double>(const std::string&, const ModelConfig&,
                                                   const std::string&);

}  // namespace srmt::model
