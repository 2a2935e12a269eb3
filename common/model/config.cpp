// ModelConfig validation, presets and JSON form.
#include "common/model/config.hpp"

#include <nlohmann/json.hpp>

#include "common/util/check.hpp"
#include "common/util/enum_names.hpp"
#include "common/util/json_input.hpp"

namespace srmt::model {

namespace {

// In CoreKind order.
constexpr const char* kCoreNames[] = {"srmt", "rmt", "attention", "empty", "gru"};

}  // namespace

const char* CoreName(CoreKind core) { return util::NameIn(kCoreNames, core); }

const char* ComputeName(nn::Compute compute) {
  return compute == nn::Compute::kBf16 ? "bf16" : "fp32";
}

nn::Compute ParseCompute(const std::string& name) {
  if (name == "fp32") return nn::Compute::kFp32;
  if (name == "bf16") return nn::Compute::kBf16;
  SRMT_CHECK(false, "compute: unknown arithmetic '{}' (fp32, bf16)", name);
  return nn::Compute::kFp32;
}

CoreKind ParseCore(const std::string& name) {
  const std::optional<CoreKind> core = util::ValueIn<CoreKind>(kCoreNames, name);
  SRMT_CHECK(core.has_value(), "core: unknown core '{}' ({})", name, util::NamesIn(kCoreNames));
  return *core;
}

void ModelConfig::Validate() const {
  SRMT_CHECK(obs_channels >= 1, "obs_channels must be >= 1, got {}", obs_channels);
  SRMT_CHECK(obs_size >= 1, "obs_size must be >= 1, got {}", obs_size);
  SRMT_CHECK(num_filters >= 1, "num_filters must be >= 1, got {}", num_filters);
  SRMT_CHECK(num_res_blocks >= 0, "num_res_blocks must be >= 0, got {}", num_res_blocks);
  SRMT_CHECK(hidden_size >= 1, "hidden_size must be >= 1, got {}", hidden_size);
  SRMT_CHECK(num_heads >= 1 && hidden_size % num_heads == 0,
             "num_heads must divide hidden_size ({} vs {})", num_heads, hidden_size);
  SRMT_CHECK(history_len >= 0, "history_len must be >= 0, got {}", history_len);
  SRMT_CHECK(num_actions >= 1, "num_actions must be >= 1, got {}", num_actions);
  SRMT_CHECK(max_position_embeddings >= history_len + 2,
             "max_position_embeddings must be >= history_len + 2 ({} vs {})",
             max_position_embeddings, history_len + 2);
  SRMT_CHECK(dropout >= 0 && dropout < 1, "dropout must be in [0, 1), got {}", dropout);
  SRMT_CHECK(layer_norm_eps > 0, "layer_norm_eps must be > 0, got {}", layer_norm_eps);
  // Upper limits (the experiment config's too): a typo or a hostile checkpoint must not end in
  // a bare bad_alloc after allocating gigabytes.
  struct Limit {
    const char* key;
    int64_t value, max;
  };
  for (const Limit& l :
       {Limit{"obs_channels", obs_channels, 64}, Limit{"obs_size", obs_size, 257},
        Limit{"num_filters", num_filters, 4096}, Limit{"num_res_blocks", num_res_blocks, 256},
        Limit{"hidden_size", hidden_size, 16384}, Limit{"num_heads", num_heads, 1024},
        Limit{"history_len", history_len, 65536}, Limit{"num_actions", num_actions, 64},
        Limit{"max_position_embeddings", max_position_embeddings, 1 << 20}}) {
    SRMT_CHECK(l.value <= l.max, "{} must be at most {}, got {}", l.key, l.max, l.value);
  }
}

std::string ModelConfig::ToJson() const {
  nlohmann::ordered_json j;
  j["core"] = CoreName(core);
  j["obs_channels"] = obs_channels;
  j["obs_size"] = obs_size;
  j["num_filters"] = num_filters;
  j["num_res_blocks"] = num_res_blocks;
  j["hidden_size"] = hidden_size;
  j["num_heads"] = num_heads;
  j["history_len"] = history_len;
  j["num_actions"] = num_actions;
  j["max_position_embeddings"] = max_position_embeddings;
  j["dropout"] = dropout;
  j["layer_norm_eps"] = layer_norm_eps;
  if (compute != nn::Compute::kFp32) j["compute"] = ComputeName(compute);
  return j.dump();
}

ModelConfig ModelConfig::FromJson(const std::string& text) {
  nlohmann::json j;
  try {
    j = util::ParseJson(text, "model config");
  } catch (const std::invalid_argument& e) {
    SRMT_CHECK(false, "{}", e.what());
  }
  SRMT_CHECK(j.is_object(), "model config must be a JSON object");
  ModelConfig c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const bool int_key = k != "core" && k != "dropout" && k != "layer_norm_eps" && k != "compute";
    if (int_key && it->is_number_integer()) {
      const bool fits = it->is_number_unsigned()
                            ? it->get<uint64_t>() <= uint64_t(INT32_MAX)
                            : it->get<int64_t>() >= INT32_MIN && it->get<int64_t>() <= INT32_MAX;
      SRMT_CHECK(fits, "model config key '{}': {} is out of range", k, it->dump());
    }
    try {
      if (k == "core")
        c.core = ParseCore(it->get<std::string>());
      else if (k == "obs_channels")
        c.obs_channels = it->get<int>();
      else if (k == "obs_size")
        c.obs_size = it->get<int>();
      else if (k == "num_filters")
        c.num_filters = it->get<int>();
      else if (k == "num_res_blocks")
        c.num_res_blocks = it->get<int>();
      else if (k == "hidden_size")
        c.hidden_size = it->get<int>();
      else if (k == "num_heads")
        c.num_heads = it->get<int>();
      else if (k == "history_len")
        c.history_len = it->get<int>();
      else if (k == "num_actions")
        c.num_actions = it->get<int>();
      else if (k == "max_position_embeddings")
        c.max_position_embeddings = it->get<int>();
      else if (k == "dropout")
        c.dropout = it->get<double>();
      else if (k == "layer_norm_eps")
        c.layer_norm_eps = it->get<double>();
      else if (k == "compute")
        c.compute = ParseCompute(it->get<std::string>());
      else
        SRMT_CHECK(false, "model config: unknown key '{}'", k);
    } catch (const nlohmann::json::exception& e) {
      SRMT_CHECK(false, "model config key '{}' has the wrong type: {}", k, e.what());
    }
  }
  c.Validate();
  return c;
}

namespace {

// The presets, the one table of them (config::ApplyModelPreset reads it too).
struct PresetSizes {
  const char* name;
  int obs_size, num_filters, num_res_blocks, hidden_size, num_heads;
};
constexpr PresetSizes kPresets[] = {
    {"bottleneck", 5, 8, 1, 16, 4},
    {"lifelong", 11, 64, 8, 512, 8},
};

}  // namespace

std::string PresetNames() {
  std::string names;
  for (const PresetSizes& p : kPresets) names += (names.empty() ? "" : ", ") + std::string(p.name);
  return names;
}

std::optional<ModelConfig> FindPreset(const std::string& name, CoreKind core) {
  for (const PresetSizes& p : kPresets) {
    if (name != p.name) continue;
    ModelConfig c;
    c.core = core;
    c.obs_size = p.obs_size;
    c.num_filters = p.num_filters;
    c.num_res_blocks = p.num_res_blocks;
    c.hidden_size = p.hidden_size;
    c.num_heads = p.num_heads;
    return c;
  }
  return std::nullopt;
}

ModelConfig Preset(const std::string& name, CoreKind core) {
  std::optional<ModelConfig> c = FindPreset(name, core);
  SRMT_CHECK(c.has_value(), "preset: unknown preset '{}' ({})", name, PresetNames());
  return *c;
}

}  // namespace srmt::model
