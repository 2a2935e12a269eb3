// The experiment-config flags of every training process (srmt_train, srmt_learner,
// srmt_actor, srmt_bc): --config FILE and --set section.key=value (repeatable), declared and
// resolved in one place.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/config/loader.hpp"

namespace srmt::config {

struct ConfigFlags {
  std::string path;                    // --config
  std::vector<std::string> overrides;  // --set, in order
};

// Declares --config and --set on `app`; returns --config (e.g. to mark it ->required()).
// `resumable`: the command also takes --resume, whose checkpoint's config is the default.
inline CLI::Option* AddConfigFlags(CLI::App& app, ConfigFlags& flags, bool resumable = false) {
  CLI::Option* config =
      app.add_option("--config", flags.path,
                     resumable ? "experiment YAML (deploy/configs/...); with --resume: default "
                                 "the run's own"
                               : "experiment YAML (deploy/configs/...)")
          ->check(CLI::ExistingFile);
  app.add_option("--set", flags.overrides, "override key.sub=value (repeatable)");
  return config;
}

// The config the flags name, --set applied; without --config, `resumed_yaml` (a resumed
// checkpoint's own config) with --set applied. Throws ConfigError naming a bad key or value.
inline Config LoadConfig(const ConfigFlags& flags, const std::string* resumed_yaml = nullptr) {
  if (flags.path.empty() && resumed_yaml) return LoadConfigString(*resumed_yaml, flags.overrides);
  return LoadConfigFile(flags.path, flags.overrides);
}

}  // namespace srmt::config
