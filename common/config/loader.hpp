// Loads the experiment config from YAML with `base` includes and `key.sub=value` overrides.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/config/config.hpp"

namespace srmt::config {

// A config file is a map of sections (experiment, ppo, optimizer, sampling, env, model) of
// key: value pairs; anything absent keeps its default. A top-level `base: other.yaml` (a
// path relative to the file that names it) is loaded first and this file's keys override
// it, recursively; a cycle is an error. The model preset (model.preset) is applied before
// the other model keys, so sizes given explicitly win over the preset's. Overrides
// "section.key=value" (value in YAML syntax) apply after all files. Unknown sections or
// keys, wrongly typed or invalid values throw ConfigError naming the full key.
Config LoadConfigFile(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides = {});
// The same from YAML text; a `base` is resolved against base_dir.
Config LoadConfigString(std::string_view yaml, const std::vector<std::string>& overrides = {},
                        const std::filesystem::path& base_dir = ".");

// The resolved config as YAML (every key, presets expanded); LoadConfigString of it gives
// back an equal config.
std::string ToYaml(const Config& config);

}  // namespace srmt::config
