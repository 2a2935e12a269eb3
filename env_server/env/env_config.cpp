// Parsing of the enum spellings and validation of an EnvConfig against its map.
#include "env_server/env/env_config.hpp"

#include <fmt/format.h>

#include <array>
#include <stdexcept>
#include <utility>

#include "env_server/env/placement.hpp"
#include "env_server/map/components.hpp"

namespace srmt::env {
namespace {

template <typename E, size_t N>
E ParseEnum(std::string_view value, std::string_view key,
            const std::array<std::pair<std::string_view, E>, N>& names) {
  for (const auto& [name, e] : names) {
    if (name == value) return e;
  }
  std::string allowed;
  for (const auto& [name, e] : names) {
    if (!allowed.empty()) allowed += "|";
    allowed += name;
  }
  throw std::invalid_argument(fmt::format("unknown {} '{}' (expected {})", key, value, allowed));
}

constexpr std::array<std::pair<std::string_view, CollisionSystem>, 3> kCollisionNames{{
    {"priority", CollisionSystem::kPriority},
    {"block_both", CollisionSystem::kBlockBoth},
    {"soft", CollisionSystem::kSoft},
}};
constexpr std::array<std::pair<std::string_view, OnTarget>, 3> kOnTargetNames{{
    {"finish", OnTarget::kFinish},
    {"nothing", OnTarget::kNothing},
    {"restart", OnTarget::kRestart},
}};
constexpr std::array<std::pair<std::string_view, ObservationType>, 2> kObservationNames{{
    {"default", ObservationType::kDefault},
    {"srmt", ObservationType::kSrmt},
}};
constexpr std::array<std::pair<std::string_view, RewardType>, 6> kRewardNames{{
    {"sparse", RewardType::kSparse},
    {"dense", RewardType::kDense},
    {"directional", RewardType::kDirectional},
    {"directional_negative", RewardType::kDirectionalNegative},
    {"moving_negative", RewardType::kMovingNegative},
    {"lifelong_path", RewardType::kLifelongPath},
}};

constexpr std::array<std::pair<std::string_view, PathPlanner>, 2> kPlannerNames{{
    {"shortest", PathPlanner::kShortest},
    {"follower", PathPlanner::kFollower},
}};

constexpr std::array<std::pair<std::string_view, PogemaVersion>, 2> kPogemaVersionNames{{
    {"1.3", PogemaVersion::k1_3},
    {"2.0", PogemaVersion::k2_0},
}};

template <typename E, size_t N>
std::string_view NameOf(E v, const std::array<std::pair<std::string_view, E>, N>& names) {
  for (const auto& [name, e] : names) {
    if (e == v) return name;
  }
  return "?";
}

void CheckCell(const Grid& grid, Pos p, std::string_view key, size_t i) {
  if (!grid.InBounds(p)) {
    throw std::invalid_argument(fmt::format("{}[{}] = [{}, {}] is outside the {}x{} map", key, i,
                                            p.r, p.c, grid.rows(), grid.cols()));
  }
  if (grid.IsObstacle(p)) {
    throw std::invalid_argument(
        fmt::format("{}[{}] = [{}, {}] is on an obstacle", key, i, p.r, p.c));
  }
}

}  // namespace

CollisionSystem ParseCollisionSystem(std::string_view value, std::string_view key) {
  return ParseEnum(value, key, kCollisionNames);
}
OnTarget ParseOnTarget(std::string_view value, std::string_view key) {
  return ParseEnum(value, key, kOnTargetNames);
}
ObservationType ParseObservationType(std::string_view value, std::string_view key) {
  return ParseEnum(value, key, kObservationNames);
}
RewardType ParseRewardType(std::string_view value, std::string_view key) {
  return ParseEnum(value, key, kRewardNames);
}
std::string_view ToString(CollisionSystem v) { return NameOf(v, kCollisionNames); }
std::string_view ToString(OnTarget v) { return NameOf(v, kOnTargetNames); }
std::string_view ToString(ObservationType v) { return NameOf(v, kObservationNames); }
std::string_view ToString(RewardType v) { return NameOf(v, kRewardNames); }
PathPlanner ParsePathPlanner(std::string_view value, std::string_view key) {
  return ParseEnum(value, key, kPlannerNames);
}
std::string_view ToString(PathPlanner v) { return NameOf(v, kPlannerNames); }
PogemaVersion ParsePogemaVersion(std::string_view value, std::string_view key) {
  return ParseEnum(value, key, kPogemaVersionNames);
}
std::string_view ToString(PogemaVersion v) { return NameOf(v, kPogemaVersionNames); }

int EnvConfig::ResolvedNumAgents() const {
  if (num_agents > 0) return num_agents;
  return agents_xy.empty() ? 1 : int(agents_xy.size());
}

void EnvConfig::Validate(const Grid& grid) const {
  if (obs_radius < 1) {
    throw std::invalid_argument(fmt::format("obs_radius must be >= 1, got {}", obs_radius));
  }
  if (max_episode_steps < 1) {
    throw std::invalid_argument(
        fmt::format("max_episode_steps must be >= 1, got {}", max_episode_steps));
  }
  if (episode_obs_radius < 0) {
    throw std::invalid_argument(
        fmt::format("episode_obs_radius must be >= 0, got {}", episode_obs_radius));
  }
  if (num_agents < 0) {
    throw std::invalid_argument(fmt::format("num_agents must be >= 0, got {}", num_agents));
  }
  if (agents_xy.empty() != targets_xy.empty()) {
    throw std::invalid_argument(agents_xy.empty() ? "targets_xy is given without agents_xy"
                                                  : "agents_xy is given without targets_xy");
  }
  if (agents_xy.empty() && UsesPossiblePositions(grid)) {
    // Drawn from the map's '@' and '$' cells (letters and '.' count as both).
    const size_t n = size_t(ResolvedNumAgents());
    if (grid.possible_agents_xy().size() < n || grid.possible_targets_xy().size() < n) {
      throw std::invalid_argument(fmt::format(
          "num_agents = {}: the {}x{} map marks only {} possible starts and {} possible goals", n,
          grid.rows(), grid.cols(), grid.possible_agents_xy().size(),
          grid.possible_targets_xy().size()));
    }
    return;
  }
  if (agents_xy.empty()) {
    // Generated at reset: each start reserves itself and its goal in one component, so the map
    // holds sum(floor(size / 2)) pairs whatever the seed.
    const Components components(grid);
    int64_t pairs = 0;
    for (int k = 0; k < components.count(); ++k) pairs += components.Size(k) / 2;
    if (ResolvedNumAgents() > pairs) {
      throw std::invalid_argument(
          fmt::format("num_agents = {}: the {}x{} map holds at most {} start/goal pairs",
                      ResolvedNumAgents(), grid.rows(), grid.cols(), pairs));
    }
    return;
  }
  if (agents_xy.size() != targets_xy.size()) {
    throw std::invalid_argument(fmt::format("agents_xy has {} agents but targets_xy has {}",
                                            agents_xy.size(), targets_xy.size()));
  }
  if (num_agents > int(agents_xy.size())) {
    throw std::invalid_argument(fmt::format("num_agents = {} but agents_xy has only {} agents",
                                            num_agents, agents_xy.size()));
  }
  const size_t n = size_t(ResolvedNumAgents());
  std::vector<int32_t> start_of(size_t(grid.size()), -1);
  for (size_t i = 0; i < n; ++i) {
    CheckCell(grid, agents_xy[i], "agents_xy", i);
    int32_t& seen = start_of[size_t(grid.Index(agents_xy[i]))];
    if (seen >= 0) {
      throw std::invalid_argument(fmt::format("agents_xy[{}] = [{}, {}] duplicates agents_xy[{}]",
                                              i, agents_xy[i].r, agents_xy[i].c, seen));
    }
    seen = int32_t(i);
    if (targets_xy[i].empty()) {
      throw std::invalid_argument(fmt::format("targets_xy[{}] is empty", i));
    }
  }
  const Components components(grid);
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < targets_xy[i].size(); ++k) {
      const Pos g = targets_xy[i][k];
      const std::string key = targets_xy[i].size() == 1 ? fmt::format("targets_xy[{}]", i)
                                                        : fmt::format("targets_xy[{}][{}]", i, k);
      if (!grid.InBounds(g)) {
        throw std::invalid_argument(fmt::format("{} = [{}, {}] is outside the {}x{} map", key, g.r,
                                                g.c, grid.rows(), grid.cols()));
      }
      if (grid.IsObstacle(g)) {
        throw std::invalid_argument(fmt::format("{} = [{}, {}] is on an obstacle", key, g.r, g.c));
      }
      // A goal in another component than the start is legal, as in POGEMA: the agent never gets
      // there (its path channel is empty, the planners stand still or wander).
    }
    // Lifelong sampling needs a second cell to move the goal to.
    if (on_target == OnTarget::kRestart && targets_xy[i].size() == 1 &&
        components.Size(components.Label(agents_xy[i])) < 2) {
      throw std::invalid_argument(fmt::format(
          "agents_xy[{}] = [{}, {}] is alone in its component: on_target=restart cannot draw "
          "new goals for it",
          i, agents_xy[i].r, agents_xy[i].c));
    }
  }
}

}  // namespace srmt::env
