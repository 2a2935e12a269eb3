// Follower's planner: static penalties, dynamic counts, A* replanned every step.
#include "env_server/env/follower_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "common/util/check.hpp"

namespace srmt::env {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Follower's neighbour order: (0,1), (1,0), (-1,0), (0,-1).
constexpr int kDr[4] = {0, 1, -1, 0};
constexpr int kDc[4] = {1, 0, 0, -1};

struct Node {
  float f;
  float g;
  int32_t cell;
};
// Follower's Node::operator>: the open list pops the smallest f, and among (nearly) equal f the
// smallest g.
struct Greater {
  bool operator()(const Node& a, const Node& b) const {
    return a.f > b.f || (std::fabs(a.f - b.f) < 1e-5f && a.g > b.g);
  }
};

}  // namespace

FollowerPlanner::FollowerPlanner(const Grid& grid, std::shared_ptr<const PenaltyMap> penalties,
                                 FollowerPlannerOptions options)
    : penalties_(std::move(penalties)),
      options_(options),
      occupations_(size_t(grid.size()), 0.0f),
      h_(size_t(grid.size()), kInf),
      g_(size_t(grid.size()), kInf),
      parent_(size_t(grid.size()), -1),
      stamp_(size_t(grid.size()), 0) {
  SRMT_CHECK(!options_.static_cost || penalties_ != nullptr);
}

float FollowerPlanner::StepCost(int32_t cell) const {
  float cost = options_.static_cost ? penalties_->At(cell) : 1.0f;
  if (options_.dynamic_cost) cost += occupations_[size_t(cell)];
  return cost;
}

void FollowerPlanner::ComputeHeuristic(const Grid& grid, int32_t goal) {
  const int cols = grid.cols();
  std::fill(h_.begin(), h_.end(), kInf);
  using Item = std::pair<float, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  h_[size_t(goal)] = 0.0f;
  open.push({0.0f, goal});
  while (!open.empty()) {
    const auto [d, v] = open.top();
    open.pop();
    if (d > h_[size_t(v)]) continue;
    const Pos p = grid.At(v);
    for (int k = 0; k < 4; ++k) {
      const Pos q{p.r + kDr[k], p.c + kDc[k]};
      if (!grid.IsFree(q)) continue;
      const int32_t n = q.r * cols + q.c;
      const float cost = options_.static_cost ? penalties_->At(n) : 1.0f;
      if (h_[size_t(n)] > d + cost) {
        h_[size_t(n)] = d + cost;
        open.push({h_[size_t(n)], n});
      }
    }
  }
}

void FollowerPlanner::Plan(const Grid& grid, int32_t start, int32_t goal) {
  const int cols = grid.cols();
  path_.clear();
  if (start == goal || h_[size_t(start)] == kInf) return;
  if (++search_ == 0) {  // stamp wrap-around: clear once every 2^32 searches
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    search_ = 1;
  }
  auto g = [&](int32_t c) { return stamp_[size_t(c)] == search_ ? g_[size_t(c)] : kInf; };
  std::priority_queue<Node, std::vector<Node>, Greater> open;
  stamp_[size_t(start)] = search_;
  g_[size_t(start)] = 0.0f;
  parent_[size_t(start)] = -1;
  open.push({h_[size_t(start)], 0.0f, start});
  bool found = false;
  while (!open.empty()) {
    const Node cur = open.top();
    open.pop();
    if (g(cur.cell) < cur.g) continue;  // a stale entry
    if (cur.cell == goal) {
      found = true;
      break;
    }
    const Pos p = grid.At(cur.cell);
    for (int k = 0; k < 4; ++k) {
      const Pos q{p.r + kDr[k], p.c + kDc[k]};
      if (!grid.IsFree(q)) continue;
      const int32_t n = q.r * cols + q.c;
      const float ng = cur.g + StepCost(n);
      if (g(n) > ng) {
        stamp_[size_t(n)] = search_;
        g_[size_t(n)] = ng;
        parent_[size_t(n)] = cur.cell;
        open.push({ng + h_[size_t(n)], ng, n});
      }
    }
  }
  if (!found) return;
  for (int32_t c = goal; c != -1; c = parent_[size_t(c)]) path_.push_back(c);
  std::reverse(path_.begin(), path_.end());
}

void FollowerPlanner::Update(const Grid& grid, Pos position, Pos goal,
                             std::span<const int32_t> seen_agents) {
  SRMT_CHECK_EQ(size_t(grid.size()), occupations_.size());
  const int32_t here = grid.Index(position), target = grid.Index(goal);
  if (here == target) return;
  if (target != goal_) {
    if (options_.reset_dynamic_cost) std::fill(occupations_.begin(), occupations_.end(), 0.0f);
    goal_ = target;
    ComputeHeuristic(grid, target);
  }
  for (int32_t c : seen_agents) occupations_[size_t(c)] += 1.0f;
  Plan(grid, here, target);
}

void SeenAgents(const Grid& grid, std::span<const int32_t> occupant, Pos position, int self,
                int radius, std::vector<int32_t>& out) {
  out.clear();
  const int r0 = std::max(0, position.r - radius),
            r1 = std::min(grid.rows() - 1, position.r + radius);
  const int c0 = std::max(0, position.c - radius),
            c1 = std::min(grid.cols() - 1, position.c + radius);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const int32_t cell = r * grid.cols() + c;
      const int32_t a = occupant[size_t(cell)];
      if (a >= 0 && a != self) out.push_back(cell);
    }
  }
}

void FollowerPlannerSet::Reset(const Grid& grid, int num_agents, FollowerPlannerOptions options) {
  auto penalties = options.static_cost ? PenaltyMapCache::Global().Get(grid) : nullptr;
  planners_.clear();
  planners_.reserve(size_t(num_agents));
  for (int i = 0; i < num_agents; ++i) planners_.emplace_back(grid, penalties, options);
}

void FollowerPlannerSet::Update(const Grid& grid, std::span<const Pos> positions,
                                std::span<const Pos> targets, std::span<const uint8_t> active,
                                int radius) {
  const size_t n = planners_.size();
  SRMT_CHECK_EQ(positions.size(), n);
  occupant_.assign(size_t(grid.size()), -1);
  for (size_t i = 0; i < n; ++i) {
    if (active[i]) occupant_[size_t(grid.Index(positions[i]))] = int32_t(i);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!active[i] || positions[i] == targets[i]) continue;  // Follower leaves these alone
    SeenAgents(grid, occupant_, positions[i], int(i), radius, seen_);
    planners_[i].Update(grid, positions[i], targets[i], seen_);
  }
}

FollowerPlannerPolicy::FollowerPlannerPolicy(uint64_t seed, FollowerPlannerOptions options)
    : options_(options), rng_(seed) {}

void FollowerPlannerPolicy::Reset(uint64_t seed) {
  rng_.Seed(util::DeriveSeed(seed, 0x666c7772));  // "flwr"
  planners_ = {};
}

void FollowerPlannerPolicy::Act(const PolicyInput& in, std::span<int32_t> actions) {
  const size_t n = in.positions.size();
  if (planners_.size() != n) planners_.Reset(in.grid, int(n), options_);  // a new episode
  planners_.Update(in.grid, in.positions, in.targets, in.active, in.obs_radius);
  for (size_t i = 0; i < n; ++i) {
    const int32_t random = int32_t(rng_.Below(kNumActions));  // drawn for every agent: stable
    actions[i] = 0;
    if (!in.active[i] || in.positions[i] == in.targets[i]) continue;
    const int32_t next = planners_[int(i)].next_cell();
    actions[i] = next >= 0 ? ActionBetween(in.positions[i], in.grid.At(next)) : random;
  }
}

}  // namespace srmt::env
