// AgentMemory: the history FIFO, per-env episode starts, first_step flags, row groups.
#include "common/model/agent_memory.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace srmt::model {
namespace {

TEST(AgentMemory, StartsEveryEnvOnAFirstStepWithZeroState) {
  AgentMemory m(2, 3, 4, 2);
  EXPECT_EQ(m.rows(), 6);
  for (uint8_t f : m.first_step()) EXPECT_EQ(f, 1);
  for (float x : m.memory()) EXPECT_EQ(x, 0.0f);
  for (float x : m.history()) EXPECT_EQ(x, 0.0f);
  EXPECT_EQ(std::vector<int32_t>(m.group().begin(), m.group().end()),
            (std::vector<int32_t>{0, 0, 0, 1, 1, 1}));
}

TEST(AgentMemory, HistoryIsAFifoOfEncoderOutputsOldestFirst) {
  const int E = 1, A = 2, H = 2, L = 3;
  AgentMemory m(E, A, H, L);
  for (int step = 1; step <= 4; ++step) {
    std::vector<float> mem(A * H), enc(A * H);
    for (int r = 0; r < A; ++r)
      for (int h = 0; h < H; ++h) {
        mem[r * H + h] = float(-100 * step - 10 * r - h);
        enc[r * H + h] = float(100 * step + 10 * r + h);
      }
    m.Update(mem, enc);
    EXPECT_EQ(std::vector<float>(m.memory().begin(), m.memory().end()), mem);
  }
  for (uint8_t f : m.first_step()) EXPECT_EQ(f, 0);
  // After 4 updates with L = 3 the history holds steps 2, 3, 4 (oldest first).
  for (int r = 0; r < A; ++r)
    for (int l = 0; l < L; ++l)
      for (int h = 0; h < H; ++h)
        EXPECT_EQ(m.history()[(r * L + l) * H + h], float(100 * (l + 2) + 10 * r + h))
            << "row " << r << " slot " << l;
}

TEST(AgentMemory, StartEpisodeResetsOnlyThatEnv) {
  AgentMemory m(2, 2, 1, 2);
  m.Update(std::vector<float>{1, 2, 3, 4}, std::vector<float>{5, 6, 7, 8});
  m.StartEpisode(1);
  EXPECT_EQ(std::vector<float>(m.memory().begin(), m.memory().end()),
            (std::vector<float>{1, 2, 0, 0}));
  EXPECT_EQ(std::vector<float>(m.history().begin(), m.history().end()),
            (std::vector<float>{0, 5, 0, 6, 0, 0, 0, 0}));
  EXPECT_EQ(std::vector<uint8_t>(m.first_step().begin(), m.first_step().end()),
            (std::vector<uint8_t>{0, 0, 1, 1}));
}

}  // namespace
}  // namespace srmt::model
