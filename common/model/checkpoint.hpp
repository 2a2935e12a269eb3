// Checkpoints: safetensors whose tensor names, shapes and layouts are the reference PyTorch
// state_dict's, with the model config (JSON) in the metadata under "srmt_model_config".
#pragma once

#include <map>
#include <string>

#include "common/model/model.hpp"
#include "common/safetensors/safetensors.hpp"

namespace srmt::model {

// No trained weight comes near this; a checkpoint with one (a 3e38 once loaded and gave NaN
// logits) is refused on load, and an update that makes one is refused (ppo_learner.cpp).
inline constexpr float kMaxAbsWeight = 1e6f;

inline constexpr const char* kConfigKey = "srmt_model_config";
inline constexpr const char* kFormatKey = "format";
inline constexpr const char* kFormat = "srmt-fleet/checkpoint-v1";

// Writes every parameter as F32 (atomically). `extra` metadata is added beside the config.
template <typename T>
void SaveCheckpoint(const SrmtModel<T>& model, const std::string& path,
                    const std::map<std::string, std::string>& extra = {});

// Copies the file's tensors into `model`'s parameters, checking that every expected name is
// present with the expected shape and dtype F32 and that no unexpected tensor is there
// (GPT-2's constant attention-mask buffers `*.attn.bias`/`*.masked_bias` are skipped).
template <typename T>
void LoadParams(const safetensors::File& file, const std::string& what, SrmtModel<T>& model);

// Reads the config from the metadata, builds the model and loads its parameters.
template <typename T>
SrmtModel<T> LoadCheckpoint(const std::string& path);

// The parameters of the checkpoint at `path` for a model of config `expected` (a warm start);
// throws std::invalid_argument naming `what`, the file and both configs when its model differs.
template <typename T>
std::vector<T> LoadParamsFor(const std::string& path, const ModelConfig& expected,
                             const std::string& what);

}  // namespace srmt::model
