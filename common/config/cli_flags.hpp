// The experiment-config flags of every training process (srmt_train, srmt_learner,
// srmt_actor, srmt_bc): --config FILE and --set section.key=value (repeatable), declared and
// resolved in one place.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.hpp"
#include "common/config/loader.hpp"

namespace srmt::config {

struct ConfigFlags {
  std::string path;                    // --config
  std::vector<std::string> overrides;  // --set, in order
  // Flags that are config keys (AddConfigKeyFlag): key and the flag's option.
  std::vector<std::pair<std::string, const CLI::Option*>> key_flags;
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

// Declares a flag that is a config key: `FLAG V` is `--set KEY=V`, applied before the --set
// given (so an explicit --set of the same key wins); the resolved config, and so the run's
// config.yaml and checkpoints, hold it. The key's own check judges the value.
inline CLI::Option* AddConfigKeyFlag(CLI::App& app, ConfigFlags& flags, const std::string& flag,
                                     const std::string& key, const std::string& help) {
  CLI::Option* option =
      app.add_option(flag, CLI::callback_t{}, help + " (the config key " + key + ")")
          ->expected(1)
          ->type_name("VALUE");
  flags.key_flags.emplace_back(key, option);
  return option;
}

// The overrides in force: the config-key flags given (in declaration order), then --set.
inline std::vector<std::string> Overrides(const ConfigFlags& flags) {
  std::vector<std::string> all;
  for (const auto& [key, option] : flags.key_flags) {
    if (option->count() > 0) all.push_back(key + "=" + option->results().back());
  }
  all.insert(all.end(), flags.overrides.begin(), flags.overrides.end());
  return all;
}

// The config the flags name, the overrides applied; without --config, `resumed_yaml` (a
// resumed checkpoint's own config) with them applied. Throws ConfigError naming a bad key or
// value.
inline Config LoadConfig(const ConfigFlags& flags, const std::string* resumed_yaml = nullptr) {
  const std::vector<std::string> overrides = Overrides(flags);
  if (flags.path.empty() && resumed_yaml) return LoadConfigString(*resumed_yaml, overrides);
  return LoadConfigFile(flags.path, overrides);
}

}  // namespace srmt::config
