// The JSON scenario format shared by `srmt_env replay`, `bench` and `render`
// (docs/srmt-env-replay.md):
// {"grid", "agents_xy", "targets_xy", "collision_system", "on_target", "obs_radius",
//  "max_episode_steps", "seed", "actions"} plus optional "num_agents", "observation_type" and
// "reward_type".
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "env_server/env/env_config.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

struct Scenario {
  Grid grid;
  EnvConfig config;
  std::vector<std::vector<int32_t>> actions;  // (T,A) action rows, possibly empty
};

// Throws std::invalid_argument naming the key (and the file) on unknown keys, wrong types,
// malformed maps, bad enum values and ragged or out-of-range action rows; the environment's own
// validation (agents on obstacles, unreachable goals, ...) then runs on construction.
Scenario ParseScenario(const nlohmann::json& j, const std::string& source = "<json>");
Scenario LoadScenario(const std::filesystem::path& path);

// The scenario as JSON (without actions), e.g. to run it in another implementation.
nlohmann::json ScenarioToJson(const Grid& grid, const EnvConfig& config);

}  // namespace srmt::env
