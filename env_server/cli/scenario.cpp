// Scenario JSON parsing with key-naming errors.
#include "env_server/cli/scenario.hpp"

#include <fmt/format.h>

#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/util/json_input.hpp"
#include "env_server/map/text_file.hpp"

namespace srmt::env {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(fmt::format("{}: {}", source, what));
}

// An integer that fits an int, or an error that names the key (no silent wrap).
int AsInt(const nlohmann::json& v, const std::string& key, const std::string& source) {
  if (!v.is_number_integer()) {
    Fail(source, fmt::format("{}: expected an integer, got {}", key, util::JsonExcerpt(v)));
  }
  const bool fits = v.is_number_unsigned()
                        ? v.get<uint64_t>() <= uint64_t(std::numeric_limits<int>::max())
                        : v.get<int64_t>() >= std::numeric_limits<int>::min() &&
                              v.get<int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) {
    Fail(source, fmt::format("{}: {} is out of range (at most {})", key, util::JsonExcerpt(v),
                             std::numeric_limits<int>::max()));
  }
  return v.get<int>();
}

Pos ParsePos(const nlohmann::json& j, const std::string& source, const std::string& key) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer()) {
    Fail(source, fmt::format("{}: expected [row, col], got {}", key, util::JsonExcerpt(j)));
  }
  return {AsInt(j[0], key, source), AsInt(j[1], key, source)};
}

int GetInt(const nlohmann::json& j, const char* key, const std::string& source) {
  return AsInt(j.at(key), key, source);
}

std::string GetString(const nlohmann::json& j, const char* key, const std::string& source) {
  const auto& v = j.at(key);
  if (!v.is_string()) {
    Fail(source, fmt::format("{}: expected a string, got {}", key, util::JsonExcerpt(v)));
  }
  return v.get<std::string>();
}

}  // namespace

Scenario ParseScenario(const nlohmann::json& j, const std::string& source) {
  static const std::set<std::string> kKeys = {
      "grid",          "agents_xy",  "targets_xy",        "collision_system",
      "on_target",     "obs_radius", "max_episode_steps", "seed",
      "actions",       "num_agents", "observation_type",  "reward_type",
      "pogema_version"};
  if (!j.is_object()) Fail(source, "scenario must be a JSON object");
  for (const auto& [key, value] : j.items()) {
    if (!kKeys.count(key)) Fail(source, fmt::format("unknown key '{}'", key));
  }
  if (!j.contains("grid")) Fail(source, "missing key 'grid'");
  Scenario sc;
  try {
    sc.grid = Grid::FromString(GetString(j, "grid", source));
  } catch (const std::invalid_argument& e) {
    Fail(source, fmt::format("grid: {}", e.what()));
  }
  EnvConfig& c = sc.config;
  try {
    if (j.contains("collision_system")) {
      c.collision_system = ParseCollisionSystem(GetString(j, "collision_system", source));
    }
    if (j.contains("on_target")) c.on_target = ParseOnTarget(GetString(j, "on_target", source));
    if (j.contains("observation_type")) {
      c.observation_type = ParseObservationType(GetString(j, "observation_type", source));
    }
    if (j.contains("reward_type"))
      c.reward_type = ParseRewardType(GetString(j, "reward_type", source));
    if (j.contains("pogema_version")) {
      c.pogema_version = ParsePogemaVersion(GetString(j, "pogema_version", source));
    }
  } catch (const std::invalid_argument& e) {
    Fail(source, e.what());
  }
  if (j.contains("obs_radius")) c.obs_radius = GetInt(j, "obs_radius", source);
  if (j.contains("max_episode_steps")) c.max_episode_steps = GetInt(j, "max_episode_steps", source);
  if (j.contains("num_agents")) c.num_agents = GetInt(j, "num_agents", source);
  if (j.contains("seed")) {
    const auto& v = j.at("seed");
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0)) {
      Fail(source,
           fmt::format("seed: expected a non-negative integer, got {}", util::JsonExcerpt(v)));
    }
    c.seed = v.get<uint64_t>();
  }
  if (j.contains("agents_xy")) {
    const auto& a = j.at("agents_xy");
    if (!a.is_array()) Fail(source, "agents_xy: expected a list of [row, col]");
    for (size_t i = 0; i < a.size(); ++i) {
      c.agents_xy.push_back(ParsePos(a[i], source, fmt::format("agents_xy[{}]", i)));
    }
  }
  if (j.contains("targets_xy")) {
    const auto& t = j.at("targets_xy");
    if (!t.is_array()) Fail(source, "targets_xy: expected a list");
    for (size_t i = 0; i < t.size(); ++i) {
      const auto& e = t[i];
      std::vector<Pos> goals;
      // [r, c] is one goal; [[r, c], ...] a goal sequence.
      if (e.is_array() && !e.empty() && e[0].is_array()) {
        for (size_t k = 0; k < e.size(); ++k) {
          goals.push_back(ParsePos(e[k], source, fmt::format("targets_xy[{}][{}]", i, k)));
        }
      } else {
        goals.push_back(ParsePos(e, source, fmt::format("targets_xy[{}]", i)));
      }
      c.targets_xy.push_back(std::move(goals));
    }
  }
  if (j.contains("actions")) {
    const auto& rows = j.at("actions");
    if (!rows.is_array()) Fail(source, "actions: expected a list of action rows");
    for (size_t t = 0; t < rows.size(); ++t) {
      if (!rows[t].is_array()) Fail(source, fmt::format("actions[{}]: expected a list", t));
      std::vector<int32_t> row;
      for (size_t i = 0; i < rows[t].size(); ++i) {
        const auto& a = rows[t][i];
        if (!a.is_number_integer() || a.get<int64_t>() < 0 || a.get<int64_t>() >= kNumActions) {
          Fail(source, fmt::format("actions[{}][{}]: expected an action 0..4, got {}", t, i,
                                   util::JsonExcerpt(a)));
        }
        row.push_back(a.get<int32_t>());
      }
      sc.actions.push_back(std::move(row));
    }
  }
  try {
    c.Validate(sc.grid);
  } catch (const std::invalid_argument& e) {
    Fail(source, e.what());
  }
  const size_t agents = size_t(c.ResolvedNumAgents());
  for (size_t t = 0; t < sc.actions.size(); ++t) {
    if (sc.actions[t].size() != agents) {
      Fail(source,
           fmt::format("actions[{}]: {} actions for {} agents", t, sc.actions[t].size(), agents));
    }
  }
  return sc;
}

Scenario LoadScenario(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  return ParseScenario(util::ParseJson(text, path.string()), path.string());
}

nlohmann::json ScenarioToJson(const Grid& grid, const EnvConfig& config) {
  nlohmann::json j;
  j["grid"] = grid.ToString();
  j["collision_system"] = std::string(ToString(config.collision_system));
  j["on_target"] = std::string(ToString(config.on_target));
  j["obs_radius"] = config.obs_radius;
  j["max_episode_steps"] = config.max_episode_steps;
  j["seed"] = config.seed;
  if (!config.agents_xy.empty()) {
    nlohmann::json a = nlohmann::json::array(), t = nlohmann::json::array();
    for (Pos p : config.agents_xy) a.push_back({p.r, p.c});
    for (const auto& goals : config.targets_xy) {
      if (goals.size() == 1) {
        t.push_back({goals[0].r, goals[0].c});
      } else {
        nlohmann::json seq = nlohmann::json::array();
        for (Pos p : goals) seq.push_back({p.r, p.c});
        t.push_back(seq);
      }
    }
    j["agents_xy"] = a;
    j["targets_xy"] = t;
  } else {
    j["num_agents"] = config.ResolvedNumAgents();
  }
  return j;
}

}  // namespace srmt::env
