// Per-step reward shaping (paper Table 2 as the SRMT code computes it in its FollowerWrapper,
// plus the Follower's lifelong path-following reward).
#pragma once

#include "env_server/env/env_config.hpp"

namespace srmt::env {

// The reward of an active agent on a step without POGEMA's goal reward (which is +1 and replaces
// the shaping). `followed_path`: the move brought the agent one cell closer to the goal it had
// before the step (the next cell of a shortest path), or it stayed on that goal. `action` is the
// requested action (Moving Negative charges the request, as the SRMT code does).
inline float ShapedReward(RewardType type, bool followed_path, int action) {
  switch (type) {
    case RewardType::kSparse:
      return 0.0f;
    case RewardType::kDense:
      return -0.01f;
    case RewardType::kDirectional:
      return followed_path ? 0.005f : 0.0f;
    case RewardType::kDirectionalNegative:
      return followed_path ? -0.005f : -0.01f;
    case RewardType::kMovingNegative:
      return action == 0 ? -0.005f : -0.01f;
    case RewardType::kLifelongPath:
      return followed_path ? 0.01f : 0.0f;
  }
  return 0.0f;
}

// Whether a reward type needs the distance field of each agent's goal.
inline bool RewardNeedsPath(RewardType type) {
  return type == RewardType::kDirectional || type == RewardType::kDirectionalNegative ||
         type == RewardType::kLifelongPath;
}

}  // namespace srmt::env
