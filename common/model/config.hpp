// SRMT model configuration: core kind, sizes, presets, JSON (safetensors metadata) round trip.
#pragma once

#include <optional>
#include <string>

#include "common/nn/conv.hpp"

namespace srmt::model {

// The paper's cores: SRMT (memory + shared memory), RMT (memory, not shared), Attention (no
// memory), Empty (encoder straight to heads), GRU (hidden state as memory).
enum class CoreKind { kSrmt, kRmt, kAttention, kEmpty, kGru };

const char* CoreName(CoreKind core);
CoreKind ParseCore(const std::string& name);   // "srmt", "rmt", "attention", "empty", "gru"
const char* ComputeName(nn::Compute compute);  // "fp32", "bf16"
nn::Compute ParseCompute(const std::string& name);

struct ModelConfig {
  CoreKind core = CoreKind::kSrmt;
  int obs_channels = 3;
  int obs_size = 5;        // m: observation is obs_channels x m x m
  int num_filters = 8;     // F
  int num_res_blocks = 1;  // k
  int hidden_size = 16;    // H: encoder output, transformer width, memory size
  int num_heads = 4;
  int history_len = 8;  // past encoder outputs in the sequence
  int num_actions = 5;
  int max_position_embeddings = 16384;  // rows of core.wpe, as the reference
  double dropout = 0.1;                 // GPT-2 attn/resid/mlp dropout; only in training
  double layer_norm_eps = 1e-5;
  // The encoder's Winograd products in fp32 or bf16 (nn::Compute); a float model only. In the
  // JSON only when bf16, so fp32 models' metadata is what it was.
  nn::Compute compute = nn::Compute::kFp32;

  bool transformer() const {
    return core == CoreKind::kSrmt || core == CoreKind::kRmt || core == CoreKind::kAttention;
  }
  bool has_memory_token() const { return core == CoreKind::kSrmt || core == CoreKind::kRmt; }
  bool uses_shared_memory() const { return core == CoreKind::kSrmt; }
  // Checks every field; throws util::CheckError naming the bad key.
  void Validate() const;
  std::string ToJson() const;
  static ModelConfig FromJson(const std::string& json);
};

// "bottleneck" (F=8, k=1, H=16, 4 heads, 5x5) or "lifelong" (F=64, k=8, H=512, 8 heads, 11x11);
// throws util::CheckError naming an unknown preset.
ModelConfig Preset(const std::string& name, CoreKind core = CoreKind::kSrmt);
// The preset `name`, or nullopt when there is none.
std::optional<ModelConfig> FindPreset(const std::string& name, CoreKind core = CoreKind::kSrmt);
// "bottleneck, lifelong".
std::string PresetNames();

}  // namespace srmt::model
