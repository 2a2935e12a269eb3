// The in-process seam: bounded queue with back-pressure and close; weights snapshots.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "common/rollout/in_process.hpp"

namespace srmt::rollout {
namespace {

TrajectoryChunk ChunkWithSequence(int64_t s) {
  TrajectoryChunk c;
  c.sequence = s;
  return c;
}

TEST(ChunkQueue, KeepsOrderAndBlocksWhenFull) {
  ChunkQueue q(2);
  EXPECT_TRUE(q.Push(ChunkWithSequence(0)));
  EXPECT_TRUE(q.Push(ChunkWithSequence(1)));
  std::atomic<bool> third_in{false};
  std::thread producer([&] {
    EXPECT_TRUE(q.Push(ChunkWithSequence(2)));
    third_in = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(third_in.load());  // back-pressure: the queue is full
  EXPECT_EQ(q.size(), 2u);
  auto c = q.Pop(std::chrono::milliseconds(100));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->sequence, 0);
  producer.join();
  EXPECT_TRUE(third_in.load());
  EXPECT_GT(q.blocked_seconds(), 0.05);
  EXPECT_EQ(q.Pop(std::chrono::milliseconds(10))->sequence, 1);
  EXPECT_EQ(q.Pop(std::chrono::milliseconds(10))->sequence, 2);
  EXPECT_FALSE(q.Pop(std::chrono::milliseconds(10)).has_value());
}

TEST(ChunkQueue, CloseWakesABlockedProducerAndRefusesChunks) {
  ChunkQueue q(1);
  EXPECT_TRUE(q.Push(ChunkWithSequence(0)));
  std::atomic<int> result{-1};
  std::thread producer([&] { result = q.Push(ChunkWithSequence(1)) ? 1 : 0; });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  q.Close();
  producer.join();
  EXPECT_EQ(result.load(), 0);
  EXPECT_EQ(q.Pop(std::chrono::milliseconds(10))->sequence, 0);  // drains what is left
  EXPECT_FALSE(q.Pop(std::chrono::milliseconds(10)).has_value());
}

TEST(InProcessWeights, WaitNewerSeesPublishAndStop) {
  InProcessWeights w;
  EXPECT_EQ(w.Newest(), nullptr);
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    auto s = w.WaitNewer(-1, stop);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->version, 3);
    EXPECT_EQ(s->params, (std::vector<float>{1, 2}));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  auto snap = std::make_shared<WeightsSnapshot>();
  snap->version = 3;
  snap->params = {1, 2};
  w.Publish(snap);
  reader.join();
  std::thread waiter([&] { EXPECT_EQ(w.WaitNewer(3, stop)->version, 3); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  waiter.join();
  auto older = std::make_shared<WeightsSnapshot>();
  older->version = 2;
  EXPECT_ANY_THROW(w.Publish(older));  // versions must increase
}

TEST(TrajectoryChunk, AllocateGivesTheDocumentedSizes) {
  TrajectoryChunk c;
  c.Allocate({/*T=*/8, /*A=*/2, /*C=*/3, /*m=*/5, /*H=*/16, /*L=*/8, /*N=*/5});
  EXPECT_EQ(c.obs.size(), 9u * 2 * 3 * 5 * 5);
  EXPECT_EQ(c.history.size(), 9u * 2 * 8 * 16);
  EXPECT_EQ(c.shared_memory.size(), 9u * 2 * 16);
  EXPECT_EQ(c.logits.size(), 8u * 2 * 5);
  EXPECT_EQ(c.valids.size(), 16u);
  EXPECT_EQ(c.num_samples(), 16);
  c.CheckSizes();
  c.values.pop_back();
  EXPECT_THROW(c.CheckSizes(), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::rollout
