// Reset/Step of one environment: moves, goal handling per on_target mode, rewards, observations.
#include "env_server/env/environment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "common/util/check.hpp"
#include "env_server/env/path.hpp"
#include "env_server/env/placement.hpp"
#include "env_server/env/reward.hpp"

namespace srmt::env {

EnvBuffers::EnvBuffers(int agents, int obs_radius)
    : num_agents(agents),
      window(2 * obs_radius + 1),
      observations(size_t(agents) * kObsChannels * size_t(window) * size_t(window)),
      rewards(size_t(agents)),
      terminated(size_t(agents)),
      truncated(size_t(agents)),
      active(size_t(agents)) {}

StepOutput EnvBuffers::view() {
  return StepOutput{observations, rewards, terminated, truncated, active};
}

std::span<const float> EnvBuffers::obs(int agent) const {
  const size_t per = size_t(kObsChannels) * size_t(window) * size_t(window);
  return std::span<const float>(observations).subspan(size_t(agent) * per, per);
}

namespace {

// PogemaLifeLong._initialize_grid: one generator per agent, np.random.default_rng of the int32
// seeds that default_rng(seed).integers(np.iinfo(np.int32).max, size=n) hands out.
std::vector<util::NumpyGenerator> AgentGoalGenerators(uint64_t seed, size_t n) {
  constexpr int64_t kInt32Max = 2147483647;
  util::NumpyGenerator main_rng(seed);
  std::vector<util::NumpyGenerator> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.emplace_back(uint64_t(main_rng.Integers(0, kInt32Max)));
  return out;
}

// The config after inference of num_agents, validated against the grid. Agents marked by
// letters in the map take the place of agents_xy/targets_xy, and fix num_agents (POGEMA).
EnvConfig Validated(const Grid& grid, EnvConfig config) {
  if (!grid.marked_agents_xy().empty()) {
    if (!config.agents_xy.empty()) {
      throw std::invalid_argument(
          "the map marks agents with letters and agents_xy is given too: provide agents_xy and "
          "targets_xy only once, either as parameters or in the map");
    }
    config.agents_xy = grid.marked_agents_xy();
    config.targets_xy.clear();
    for (Pos g : grid.marked_targets_xy()) config.targets_xy.push_back({g});
    config.num_agents = 0;
  }
  config.Validate(grid);
  config.num_agents = config.ResolvedNumAgents();
  return config;
}

// Copies an m x m window (row stride `stride`) into a dense (m,m) plane. Row copies of a
// compile-time width inline into a few vector moves; a libc memcpy call per 11-float row cost
// about a third of a default-observation step.
template <int M>
void CopyWindowFixed(float* dst, const float* src, int stride) {
  for (int k = 0; k < M; ++k) std::memcpy(dst + k * M, src + size_t(k) * stride, M * sizeof(float));
}

void CopyWindow(int m, float* dst, const float* src, int stride) {
  switch (m) {
    case 3:
      return CopyWindowFixed<3>(dst, src, stride);
    case 5:
      return CopyWindowFixed<5>(dst, src, stride);
    case 7:
      return CopyWindowFixed<7>(dst, src, stride);
    case 9:
      return CopyWindowFixed<9>(dst, src, stride);
    case 11:
      return CopyWindowFixed<11>(dst, src, stride);
    case 13:
      return CopyWindowFixed<13>(dst, src, stride);
    case 15:
      return CopyWindowFixed<15>(dst, src, stride);
    case 17:
      return CopyWindowFixed<17>(dst, src, stride);
    case 21:
      return CopyWindowFixed<21>(dst, src, stride);
    default:
      for (int k = 0; k < m; ++k) {
        std::memcpy(dst + size_t(k) * m, src + size_t(k) * stride, size_t(m) * sizeof(float));
      }
  }
}

}  // namespace

Environment::Environment(Grid grid, EnvConfig config, DistanceCache* cache)
    : grid_(std::move(grid)),
      config_(Validated(grid_, std::move(config))),
      cache_(cache != nullptr ? cache : &DistanceCache::Global()),
      grid_hash_(grid_.Hash()),
      padded_(grid_, config_.obs_radius),
      components_(grid_),
      resolver_(config_.collision_system, padded_.size(), config_.num_agents),
      num_agents_(config_.num_agents),
      needs_fields_(config_.path_planner == PathPlanner::kShortest &&
                    (config_.observation_type == ObservationType::kSrmt ||
                     RewardNeedsPath(config_.reward_type))) {
  const size_t n = size_t(num_agents_);
  positions_.assign(n, 0);
  initial_positions_.assign(n, 0);
  targets_.assign(n, -1);
  active_.assign(n, 0);
  goal_index_.assign(n, 0);
  fields_.assign(n, nullptr);
  prev_positions_.assign(n, 0);
  on_goal_.assign(n, 0);
  occupancy_.assign(size_t(padded_.size()), 0.0f);
  target_marks_.assign(size_t(padded_.size()), 0.0f);
  target_counts_.assign(size_t(padded_.size()), 0);
  goal_sequences_.assign(n, {});
}

std::vector<Pos> Environment::positions() const {
  std::vector<Pos> out(static_cast<size_t>(num_agents_));
  for (int i = 0; i < num_agents_; ++i) out[size_t(i)] = position(i);
  return out;
}

std::vector<Pos> Environment::targets() const {
  std::vector<Pos> out(static_cast<size_t>(num_agents_));
  for (int i = 0; i < num_agents_; ++i) out[size_t(i)] = target(i);
  return out;
}

std::shared_ptr<const DistanceField> Environment::goal_field(int agent) {
  SRMT_CHECK(started_, "goal_field before Reset");
  Field(agent);
  return fields_[size_t(agent)];
}

const DistanceField& Environment::Field(int agent) {
  auto& f = fields_[size_t(agent)];
  if (!f) f = cache_->Get(grid_, padded_.Unpad(targets_[size_t(agent)]), grid_hash_);
  return *f;
}

void Environment::CheckOutput(const StepOutput& out) const {
  const size_t n = size_t(num_agents_);
  SRMT_CHECK_EQ(out.observations.size(), n * obs_floats_per_agent());
  SRMT_CHECK_EQ(out.active.size(), n);
  // Auto-resetting pools pass no reward/flag buffers to Reset (the final step's values stay).
  SRMT_CHECK(out.rewards.empty() || out.rewards.size() == n);
  SRMT_CHECK(out.terminated.empty() || out.terminated.size() == n);
  SRMT_CHECK(out.truncated.empty() || out.truncated.size() == n);
}

void Environment::SetTarget(int agent, int cell) {
  const size_t i = size_t(agent);
  const int old = targets_[i];
  if (old >= 0 && --target_counts_[size_t(old)] == 0) target_marks_[size_t(old)] = 0.0f;
  targets_[i] = cell;
  if (target_counts_[size_t(cell)]++ == 0) target_marks_[size_t(cell)] = 1.0f;
  fields_[i] = nullptr;
  // Fetched only when a goal changes, so the cache lock is off the per-step path.
  if (needs_fields_) Field(agent);
}

int Environment::NextTarget(int agent) {
  const size_t i = size_t(agent);
  const auto& sequence = goal_sequences_[i];
  if (sequence.size() > 1) {
    goal_index_[i] = (goal_index_[i] + 1) % int32_t(sequence.size());
    return sequence[size_t(goal_index_[i])];
  }
  return padded_.Pad(DrawGoal(goal_rngs_[i], position(agent)));
}

Pos Environment::DrawGoal(util::NumpyGenerator& rng, Pos here) const {
  if (!possible_targets_.empty()) {
    // generate_from_possible_targets. POGEMA compares the drawn (unpadded) cell with the agent's
    // padded position, so the redraw only fires for the cell r rows and columns past the
    // agent, and the agent's own cell can come again; both as POGEMA does it.
    const int r = config_.EpisodeObsRadius();
    const Pos padded_here{here.r + r, here.c + r};
    Pos next;
    do {
      next = possible_targets_[rng.ChoiceIndex(possible_targets_.size())];
    } while (next == padded_here && possible_targets_.size() > 1);
    return next;
  }
  // generate_new_target: uniform over the agent's component (its cells in row-major order);
  // 2.0 draws again while the goal is the agent's own cell, 1.3 keeps it.
  const int here_cell = grid_.Index(here);
  const auto cells = components_.Cells(components_.labels()[size_t(here_cell)]);
  int next = cells[rng.ChoiceIndex(cells.size())];
  if (config_.pogema_version == PogemaVersion::k2_0 && cells.size() > 1) {
    while (next == here_cell) next = cells[rng.ChoiceIndex(cells.size())];
  }
  return grid_.At(next);
}

std::vector<std::vector<Pos>> Environment::LifelongTargets() const {
  SRMT_CHECK(started_, "LifelongTargets before Reset");
  const size_t n = size_t(num_agents_);
  std::vector<std::vector<Pos>> out(n);
  if (config_.on_target != OnTarget::kRestart) {
    for (size_t i = 0; i < n; ++i) out[i] = {padded_.Unpad(goal_sequences_[i][0])};
    return out;
  }
  // Fresh generators, seeded as the episode's own (get_lifelong_targets_xy's temp_generators).
  std::vector<util::NumpyGenerator> rngs = AgentGoalGenerators(episode_seed_, n);
  for (size_t i = 0; i < n; ++i) {
    util::NumpyGenerator& rng = rngs[i];
    if (goal_sequences_[i].size() > 1) {
      for (int32_t g : goal_sequences_[i]) out[i].push_back(padded_.Unpad(g));
      continue;
    }
    Pos current = padded_.Unpad(goal_sequences_[i][0]);
    const Pos start = padded_.Unpad(initial_positions_[i]);
    int64_t total = std::abs(start.r - current.r) + std::abs(start.c - current.c);
    out[i].push_back(current);
    while (total < config_.max_episode_steps) {
      const Pos next = DrawGoal(rng, current);
      total += std::abs(current.r - next.r) + std::abs(current.c - next.c);
      out[i].push_back(next);
      current = next;
    }
  }
  return out;
}

void Environment::PlaceAgents() {
  const size_t n = size_t(num_agents_);
  std::vector<Pos> starts;
  if (!config_.agents_xy.empty()) {
    // Given positions: POGEMA keeps no possible lists, so goals come from the components.
    possible_targets_.clear();
    starts.assign(config_.agents_xy.begin(), config_.agents_xy.begin() + long(n));
    for (size_t i = 0; i < n; ++i) {
      const auto& goals = config_.targets_xy[i];
      // Goal sequences are a lifelong notion; finish/nothing episodes use the first goal.
      const size_t used = config_.on_target == OnTarget::kRestart ? goals.size() : 1;
      goal_sequences_[i].clear();
      for (size_t k = 0; k < used; ++k) goal_sequences_[i].push_back(padded_.Pad(goals[k]));
    }
  } else {
    Placement placed = GeneratePlacement(grid_, components_, num_agents_, episode_seed_);
    starts = std::move(placed.starts);
    for (size_t i = 0; i < n; ++i) goal_sequences_[i] = {padded_.Pad(placed.targets[i])};
    possible_targets_ = std::move(placed.possible_targets);
  }
  goal_rngs_ = AgentGoalGenerators(episode_seed_, n);
  std::fill(occupancy_.begin(), occupancy_.end(), 0.0f);
  std::fill(target_marks_.begin(), target_marks_.end(), 0.0f);
  std::fill(target_counts_.begin(), target_counts_.end(), int16_t{0});
  for (size_t i = 0; i < n; ++i) {
    positions_[i] = padded_.Pad(starts[i]);
    initial_positions_[i] = positions_[i];
    occupancy_[size_t(positions_[i])] = 1.0f;
    active_[i] = 1;
    goal_index_[i] = 0;
    targets_[i] = -1;
    SetTarget(int(i), goal_sequences_[i][0]);
  }
  if (config_.path_planner == PathPlanner::kFollower) {
    planners_.Reset(grid_, num_agents_, config_.follower);
    UpdatePlanners();
  }
}

void Environment::UpdatePlanners() {
  unpadded_positions_.resize(size_t(num_agents_));
  unpadded_targets_.resize(size_t(num_agents_));
  for (int i = 0; i < num_agents_; ++i) {
    unpadded_positions_[size_t(i)] = position(i);
    unpadded_targets_[size_t(i)] = target(i);
  }
  planners_.Update(grid_, unpadded_positions_, unpadded_targets_, active_, config_.obs_radius);
}

void Environment::Reset(const StepOutput& out) { Reset(config_.seed, out); }

void Environment::Reset(uint64_t seed, const StepOutput& out) {
  CheckOutput(out);
  episode_seed_ = seed;
  started_ = true;
  done_ = false;
  elapsed_steps_ = 0;
  PlaceAgents();
  metrics_.Reset(config_.on_target, num_agents_, config_.max_episode_steps);
  for (size_t i = 0; i < size_t(num_agents_); ++i) {
    if (!out.rewards.empty()) out.rewards[i] = 0.0f;
    if (!out.terminated.empty()) out.terminated[i] = 0;
    if (!out.truncated.empty()) out.truncated[i] = 0;
    out.active[i] = 1;
  }
  WriteObservations(out);
}

void Environment::Step(std::span<const int32_t> actions, const StepOutput& out) {
  if (!started_) throw std::logic_error("Step called before Reset");
  if (done_) throw std::logic_error("Step called after the episode ended; call Reset");
  if (actions.size() != size_t(num_agents_)) {
    throw std::invalid_argument(
        fmt::format("expected {} actions, got {}", num_agents_, actions.size()));
  }
  for (size_t i = 0; i < actions.size(); ++i) {
    if (actions[i] < 0 || actions[i] >= kNumActions) [[unlikely]] {
      throw std::invalid_argument(
          fmt::format("actions[{}] = {} is out of range [0, {})", i, actions[i], kNumActions));
    }
  }
  CheckOutput(out);
  SRMT_CHECK(!out.rewards.empty() && !out.terminated.empty() && !out.truncated.empty());
  const size_t n = size_t(num_agents_);
  std::copy(positions_.begin(), positions_.end(), prev_positions_.begin());
  resolver_.Apply(padded_, actions, active_, positions_, occupancy_);
  ++elapsed_steps_;

  bool all_on_goal = true;
  for (size_t i = 0; i < n; ++i) {
    on_goal_[i] = active_[i] && positions_[i] == targets_[i];
    all_on_goal = all_on_goal && on_goal_[i];
  }

  // Shaping, judged against the goal the agent had when it chose its action.
  const bool path_reward = RewardNeedsPath(config_.reward_type);
  const bool follower = config_.path_planner == PathPlanner::kFollower;
  for (size_t i = 0; i < n; ++i) {
    if (!active_[i]) {
      out.rewards[i] = 0.0f;
      continue;
    }
    bool followed = false;
    if (path_reward && follower) {
      // Follower's subgoal: the next cell of the path planned at the previous step.
      // (next_cell is still the previous step's plan: the planners update after the moves.)
      const int32_t next = planners_[int(i)].next_cell();
      followed = next >= 0 && padded_.inner(positions_[i]) == next;
    } else if (path_reward) {
      const DistanceField& f = Field(int(i));
      const int32_t before = f.AtIndex(padded_.inner(prev_positions_[i]));
      const int32_t after = f.AtIndex(padded_.inner(positions_[i]));
      followed = after < before || (before == 0 && after == 0);
    }
    out.rewards[i] = ShapedReward(config_.reward_type, followed, actions[i]);
  }

  switch (config_.on_target) {
    case OnTarget::kFinish:
      for (size_t i = 0; i < n; ++i) {
        if (on_goal_[i]) out.rewards[i] = 1.0f;
        // Finished agents stay on their goal, hidden, so they keep reporting terminated.
        out.terminated[i] = positions_[i] == targets_[i];
        if (on_goal_[i]) {
          active_[i] = 0;
          occupancy_[size_t(positions_[i])] = 0.0f;
        }
      }
      break;
    case OnTarget::kNothing:
      // POGEMA's cooperative MAPF: the goal reward is paid to all, once all stand on goals.
      for (size_t i = 0; i < n; ++i) {
        if (all_on_goal) out.rewards[i] = 1.0f;
        out.terminated[i] = all_on_goal;
      }
      break;
    case OnTarget::kRestart:
      for (size_t i = 0; i < n; ++i) {
        out.terminated[i] = 0;
        if (on_goal_[i]) {
          out.rewards[i] = 1.0f;
          SetTarget(int(i), NextTarget(int(i)));
        }
      }
      break;
  }

  if (follower) UpdatePlanners();

  const bool truncated = elapsed_steps_ >= config_.max_episode_steps;
  bool all_terminated = true;
  for (size_t i = 0; i < n; ++i) {
    out.truncated[i] = truncated;
    out.active[i] = active_[i];
    all_terminated = all_terminated && out.terminated[i];
  }
  done_ = truncated || all_terminated;
  metrics_.Record(on_goal_, done_);
  WriteObservations(out);
}

void Environment::WriteObservations(const StepOutput& out) {
  const int r = config_.obs_radius;
  const int m = window();
  const int cols = padded_.cols();
  const size_t plane = size_t(m) * size_t(m);
  const bool srmt = config_.observation_type == ObservationType::kSrmt;
  const float* obstacles =
      srmt ? padded_.obstacle_negative().data() : padded_.obstacle_positive().data();
  for (int i = 0; i < num_agents_; ++i) {
    float* obs = out.observations.data() + size_t(i) * kObsChannels * plane;
    float* ch_obstacles = obs;
    float* ch_agents = obs + plane;
    float* ch_targets = obs + 2 * plane;
    const int pos = positions_[size_t(i)];
    const int corner = pos - r * cols - r;  // padded cell at window (0, 0)
    CopyWindow(m, ch_obstacles, obstacles + corner, cols);
    CopyWindow(m, ch_agents, occupancy_.data() + corner, cols);
    const int target = targets_[size_t(i)];
    const int dr = pos / cols - target / cols;  // POGEMA's dx = x - fx
    const int dc = pos % cols - target % cols;
    const bool target_in_window = dr >= -r && dr <= r && dc >= -r && dc <= r;
    if (!srmt) {
      // Own target, clamped onto the window border when outside (get_square_target).
      std::memset(ch_targets, 0, plane * sizeof(float));
      const int cr = std::clamp(dr, -r, r), cc = std::clamp(dc, -r, r);
      ch_targets[size_t(r - cr) * m + size_t(r - cc)] = 1.0f;
      continue;
    }
    // Other agents' targets, anonymous: the own target's cell is cleared even when shared
    // (AnonymousTargetsWrapper).
    CopyWindow(m, ch_targets, target_marks_.data() + corner, cols);
    if (target_in_window) ch_targets[size_t(r - dr) * m + size_t(r - dc)] = 0.0f;
    // The planned path, start to goal, drawn +1 until it leaves the window; nothing on the goal
    // itself (the Follower planner returns an empty path there).
    if (pos == target) continue;
    if (config_.path_planner == PathPlanner::kFollower) {
      // Follower's path from the own cell on, until it leaves the window.
      const int pr = pos / cols, pc = pos % cols;
      for (int32_t cell : planners_[i].path()) {
        const Pos q = grid_.At(cell);
        // padded (q.r + r, q.c + r) in the window whose corner is padded (pr - r, pc - r)
        const int wr = q.r + r - (pr - r), wc = q.c + r - (pc - r);
        if (wr < 0 || wr >= m || wc < 0 || wc >= m) break;
        ch_obstacles[size_t(wr) * m + size_t(wc)] = 1.0f;
      }
      continue;
    }
    const DistanceField& f = Field(i);
    const int32_t* dist = f.values().data();
    int cur = pos;
    int d = dist[padded_.inner(cur)];
    if (d < 0) continue;  // the goal is in another component: no path to draw
    SRMT_DCHECK(d > 0);
    int wr = r, wc = r;  // window coordinates of cur
    ch_obstacles[size_t(wr) * m + size_t(wc)] = 1.0f;
    while (d > 0) {
      int step = 0;
      for (int action : kPathTieBreak) {
        const int inner = padded_.inner(cur + padded_.delta(action));
        if (inner >= 0 && dist[inner] == d - 1) {
          step = action;
          break;
        }
      }
      SRMT_DCHECK(step != 0, "distance field has no descent at cell {}", cur);
      cur += padded_.delta(step);
      wr += kActionDr[step];
      wc += kActionDc[step];
      --d;
      if (wr < 0 || wr >= m || wc < 0 || wc >= m) break;
      ch_obstacles[size_t(wr) * m + size_t(wc)] = 1.0f;
    }
  }
}

}  // namespace srmt::env
