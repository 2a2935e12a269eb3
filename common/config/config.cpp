// The experiment config: presets and validation of every key and of the relations between keys.
#include "common/config/config.hpp"

#include <fmt/format.h>

#include <cctype>
#include <regex>

#include "common/config/fields.hpp"
#include "common/model/config.hpp"

namespace srmt::config {

void ApplyModelPreset(ModelSection& section, const std::string& preset) {
  const std::optional<model::ModelConfig> found = model::FindPreset(preset);
  if (!found) {
    throw ConfigError(
        fmt::format("model.preset: must be one of {}, got '{}'", model::PresetNames(), preset));
  }
  const model::ModelConfig& sizes = *found;
  section.num_filters = sizes.num_filters;
  section.num_res_blocks = sizes.num_res_blocks;
  section.hidden_size = sizes.hidden_size;
  section.num_heads = sizes.num_heads;
  section.history_len = sizes.history_len;
  section.preset = preset;
}

namespace {

[[noreturn]] void Fail(const std::string& key, const std::string& what) {
  throw ConfigError(key + ": " + what);
}

}  // namespace

std::string BadExperimentName(const std::string& name) {
  if (name.empty() || name.size() > 100) {
    return fmt::format("must have 1 to 100 characters, got {}", name.size());
  }
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (!(std::isalnum(u) || ch == '.' || ch == '_' || ch == '-')) {
      return fmt::format("may use only A-Z a-z 0-9 . _ - (it names run folders), got '{}'",
                         std::isprint(u) ? std::string(1, ch) : fmt::format("\\x{:02x}", u));
    }
  }
  if (name[0] == '.' || name[0] == '-') {
    return fmt::format("must not start with '{}', got '{}'", name[0], name);
  }
  return "";
}

void Validate(const Config& config) {
  Config c = config;  // the visitors take mutable references
  detail::VisitSections(c, [](const char* section, auto& s) {
    detail::VisitFields(s, [section](const char* key, auto& value, const auto& rule) {
      const std::string error = rule(value);
      if (!error.empty()) Fail(std::string(section) + "." + key, error);
    });
  });
  if (const std::string why = BadExperimentName(config.experiment.name); !why.empty()) {
    Fail("experiment.name", why);
  }

  const SamplingSection& s = c.sampling;
  if (s.rollout % s.recurrence != 0) {
    Fail("sampling.recurrence",
         fmt::format("must divide sampling.rollout ({}), got {}", s.rollout, s.recurrence));
  }
  if (s.batch_size % s.rollout != 0) {
    Fail("sampling.batch_size", fmt::format("must be a multiple of sampling.rollout ({}), got {}",
                                            s.rollout, s.batch_size));
  }
  const OptimizerSection& o = c.optimizer;
  if (o.lr_adaptive_max < o.lr_adaptive_min) {
    Fail("optimizer.lr_adaptive_max",
         fmt::format("must be >= optimizer.lr_adaptive_min ({}), got {}", o.lr_adaptive_min,
                     o.lr_adaptive_max));
  }
  const EnvSection& e = c.env;
  if (e.bottleneck_max_length < e.bottleneck_min_length) {
    Fail("env.bottleneck_max_length",
         fmt::format("must be >= env.bottleneck_min_length ({}), got {}", e.bottleneck_min_length,
                     e.bottleneck_max_length));
  }
  if (e.map_source == "benchmark" && e.benchmark.empty()) {
    Fail("env.benchmark", "must be set when env.map_source is benchmark");
  }
  if (e.map_source == "map_list" && e.map_list.empty()) {
    Fail("env.map_list", "must be set when env.map_source is map_list");
  }
  try {
    std::regex pattern(e.map_name_pattern);
  } catch (const std::regex_error& err) {
    Fail("env.map_name_pattern",
         fmt::format("not a valid regular expression '{}': {}", e.map_name_pattern, err.what()));
  }
  const ModelSection& m = c.model;
  if (m.max_position_embeddings < m.history_len + 2) {
    Fail("model.max_position_embeddings",
         fmt::format("must be >= model.history_len + 2 ({}), got {}", m.history_len + 2,
                     m.max_position_embeddings));
  }
  if (m.hidden_size % m.num_heads != 0) {
    Fail("model.num_heads",
         fmt::format("must divide model.hidden_size ({}), got {}", m.hidden_size, m.num_heads));
  }
}

}  // namespace srmt::config
