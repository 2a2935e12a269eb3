// Memory, history FIFO and first-step flags of every agent of a rollout worker.
#include "common/model/agent_memory.hpp"

#include <algorithm>
#include <string>

#include "common/util/check.hpp"

namespace srmt::model {

AgentMemory::AgentMemory(int num_envs, int num_agents, int hidden_size, int history_len)
    : num_envs_(num_envs),
      num_agents_(num_agents),
      hidden_(hidden_size),
      history_len_(history_len) {
  SRMT_CHECK_GE(num_envs, 1);
  SRMT_CHECK_GE(num_agents, 1);
  SRMT_CHECK_GE(hidden_size, 1);
  SRMT_CHECK_GE(history_len, 0);
  memory_.assign(size_t(rows()) * hidden_, 0.0f);
  history_.assign(size_t(rows()) * history_len_ * hidden_, 0.0f);
  first_step_.assign(size_t(rows()), 1);
  group_.resize(size_t(rows()));
  for (int64_t r = 0; r < rows(); ++r) group_[size_t(r)] = int32_t(r / num_agents_);
}

void AgentMemory::StartEpisode(int env) {
  SRMT_CHECK_LT(env, num_envs_);
  const size_t r0 = size_t(env) * num_agents_, r1 = r0 + num_agents_;
  std::fill(memory_.begin() + r0 * hidden_, memory_.begin() + r1 * hidden_, 0.0f);
  const size_t per_row = size_t(history_len_) * hidden_;
  std::fill(history_.begin() + r0 * per_row, history_.begin() + r1 * per_row, 0.0f);
  std::fill(first_step_.begin() + r0, first_step_.begin() + r1, uint8_t{1});
}

void AgentMemory::Update(std::span<const float> new_memory, std::span<const float> encoding) {
  const size_t h = size_t(hidden_);
  SRMT_CHECK_EQ(new_memory.size(), size_t(rows()) * h);
  SRMT_CHECK_EQ(encoding.size(), size_t(rows()) * h);
  std::copy(new_memory.begin(), new_memory.end(), memory_.begin());
  if (history_len_ > 0) {
    const size_t per_row = size_t(history_len_) * h;
    for (size_t r = 0; r < size_t(rows()); ++r) {
      float* hist = history_.data() + r * per_row;  // (L,H)
      std::copy(hist + h, hist + per_row, hist);
      std::copy(encoding.begin() + r * h, encoding.begin() + (r + 1) * h, hist + per_row - h);
    }
  }
  std::fill(first_step_.begin(), first_step_.end(), uint8_t{0});
}

void AgentMemory::SaveState(checkpoint::ByteWriter& out) const {
  out.PutTag("AMEM");
  out.Put<int32_t>(num_envs_);
  out.Put<int32_t>(num_agents_);
  out.Put<int32_t>(hidden_);
  out.Put<int32_t>(history_len_);
  out.PutVector(memory_);
  out.PutVector(history_);
  out.PutVector(first_step_);
}

void AgentMemory::LoadState(checkpoint::ByteReader& in) {
  in.ExpectTag("AMEM");
  const int32_t e = in.Get<int32_t>(), a = in.Get<int32_t>(), h = in.Get<int32_t>(),
                l = in.Get<int32_t>();
  if (e != num_envs_ || a != num_agents_ || h != hidden_ || l != history_len_) {
    throw checkpoint::CheckpointError(
        in.what() + ": agent memory of " + std::to_string(e) + " envs x " + std::to_string(a) +
        " agents, H " + std::to_string(h) + ", L " + std::to_string(l) + "; this worker has " +
        std::to_string(num_envs_) + " x " + std::to_string(num_agents_) + ", H " +
        std::to_string(hidden_) + ", L " + std::to_string(history_len_));
  }
  memory_ = in.GetVector<float>(memory_.size(), "memory");
  history_ = in.GetVector<float>(history_.size(), "history");
  first_step_ = in.GetVector<uint8_t>(first_step_.size(), "first_step");
}

}  // namespace srmt::model
