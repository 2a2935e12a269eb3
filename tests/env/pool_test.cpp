// The pool: contiguous buffers equal to stepping the envs one by one, independent of the thread
// count, auto-reset keeps the final step's flags, and errors in workers reach the caller.
#include <gtest/gtest.h>

#include "env_server/env/env_pool.hpp"
#include "env_server/env/policies.hpp"

namespace srmt::env {
namespace {

EnvConfig PoolEnvConfig() {
  EnvConfig c;
  c.num_agents = 6;
  c.obs_radius = 2;
  c.collision_system = CollisionSystem::kSoft;
  c.on_target = OnTarget::kFinish;
  c.max_episode_steps = 12;
  c.observation_type = ObservationType::kSrmt;
  c.reward_type = RewardType::kDirectional;
  return c;
}

const Grid kGrid = Grid::FromString("......\n.#..#.\n......\n..##..\n......");

// Runs `steps` pool steps with seeded random actions; returns everything the pool produced.
std::vector<float> Trace(int threads, bool auto_reset, int steps) {
  PoolConfig pc;
  pc.num_envs = 5;
  pc.num_threads = threads;
  pc.seed = 3;
  pc.auto_reset = auto_reset;
  EnvPool pool(pc, {kGrid}, PoolEnvConfig());
  pool.Reset();
  util::Rng rng(17);
  std::vector<int32_t> actions(size_t(pool.num_envs() * pool.num_agents()));
  std::vector<float> trace(pool.observations().begin(), pool.observations().end());
  for (int t = 0; t < steps; ++t) {
    for (auto& a : actions) a = int32_t(rng.Below(kNumActions));
    pool.Step(actions);
    trace.insert(trace.end(), pool.observations().begin(), pool.observations().end());
    trace.insert(trace.end(), pool.rewards().begin(), pool.rewards().end());
    for (auto f : pool.terminated()) trace.push_back(f);
    for (auto f : pool.truncated()) trace.push_back(f);
    for (auto f : pool.active()) trace.push_back(f);
    for (auto f : pool.episode_done()) trace.push_back(f);
  }
  return trace;
}

TEST(EnvPool, IndependentOfThreadCount) {
  const auto one = Trace(1, true, 40);
  EXPECT_EQ(Trace(2, true, 40), one);
  EXPECT_EQ(Trace(4, true, 40), one);
  EXPECT_EQ(Trace(3, false, 20), Trace(1, false, 20));
}

TEST(EnvPool, MatchesSteppingEnvironmentsOneByOne) {
  PoolConfig pc;
  pc.num_envs = 3;
  pc.num_threads = 2;
  pc.seed = 8;
  EnvPool pool(pc, {kGrid}, PoolEnvConfig());
  pool.Reset();
  std::vector<std::unique_ptr<Environment>> envs;
  std::vector<EnvBuffers> bufs;
  for (int i = 0; i < 3; ++i) {
    envs.push_back(std::make_unique<Environment>(kGrid, PoolEnvConfig()));
    bufs.emplace_back(6, 2);
    // The pool's episode seeds: the first draw of Rng(DeriveSeed(seed, i)).
    util::Rng seeds(util::DeriveSeed(8, uint64_t(i)));
    envs.back()->Reset(seeds.Next(), bufs.back().view());
  }
  const size_t per_env = bufs[0].observations.size();
  std::vector<int32_t> actions(18);
  util::Rng rng(5);
  for (int t = 0; t < 12; ++t) {
    for (auto& a : actions) a = int32_t(rng.Below(kNumActions));
    pool.Step(actions);
    for (int i = 0; i < 3; ++i) {
      envs[size_t(i)]->Step(std::span<const int32_t>(actions).subspan(size_t(i) * 6, 6),
                            bufs[size_t(i)].view());
      const auto obs = pool.observations().subspan(size_t(i) * per_env, per_env);
      ASSERT_TRUE(std::equal(obs.begin(), obs.end(), bufs[size_t(i)].observations.begin()));
      const auto rew = pool.rewards().subspan(size_t(i) * 6, 6);
      ASSERT_TRUE(std::equal(rew.begin(), rew.end(), bufs[size_t(i)].rewards.begin()));
    }
  }
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(pool.env(i).done());  // max_episode_steps = 12
  EXPECT_EQ(pool.episodes()[0], 1);
  EXPECT_TRUE(pool.last_metrics()[0].final);
}

TEST(EnvPool, AutoResetKeepsFinalFlagsAndStartsANewEpisode) {
  PoolConfig pc;
  pc.num_envs = 2;
  pc.num_threads = 2;
  pc.auto_reset = true;
  EnvPool pool(pc, {kGrid}, PoolEnvConfig());
  pool.Reset();
  std::vector<int32_t> stay(12, 0);
  for (int t = 0; t < 11; ++t) pool.Step(stay);
  EXPECT_EQ(pool.episode_done()[0], 0);
  pool.Step(stay);  // the 12th step truncates
  EXPECT_EQ(pool.episode_done()[0], 1);
  EXPECT_EQ(pool.truncated()[0], 1);
  EXPECT_EQ(pool.env(0).elapsed_steps(), 0);  // already restarted
  EXPECT_EQ(pool.episodes()[1], 1);
  EXPECT_EQ(pool.last_metrics()[1].steps, 12);
  for (uint8_t a : pool.active()) EXPECT_EQ(a, 1);
  pool.Step(stay);
  EXPECT_EQ(pool.episode_done()[0], 0);
  EXPECT_EQ(pool.truncated()[0], 0);
}

TEST(EnvPool, BadInputs) {
  PoolConfig pc;
  pc.num_envs = 2;
  pc.num_threads = 2;
  EXPECT_THROW(EnvPool(pc, {kGrid, kGrid, kGrid}, PoolEnvConfig()), std::invalid_argument);
  EnvPool pool(pc, {kGrid}, PoolEnvConfig());
  pool.Reset();
  EXPECT_THROW(pool.Step(std::vector<int32_t>(5, 0)), std::invalid_argument);
  std::vector<int32_t> bad(12, 0);
  bad[7] = 9;  // thrown inside a worker, rethrown here
  EXPECT_THROW(pool.Step(bad), std::invalid_argument);
}

TEST(Policies, ShortestPathWalksHomeAndYieldsOnConflicts) {
  const Grid grid = Grid::FromString(".....\n.###.\n.....");
  ShortestPathPolicy policy;
  std::vector<Pos> pos{{0, 0}, {2, 4}};
  std::vector<Pos> tgt{{0, 4}, {2, 0}};
  std::vector<uint8_t> active{1, 1};
  std::vector<int32_t> actions(2);
  policy.Act({grid, pos, tgt, active}, actions);
  EXPECT_EQ(actions, (std::vector<int32_t>{4, 3}));
  // Both aim at (0,1): both stay.
  pos = {{0, 0}, {0, 2}};
  tgt = {{0, 4}, {0, 0}};
  policy.Act({grid, pos, tgt, active}, actions);
  EXPECT_EQ(actions, (std::vector<int32_t>{0, 0}));
  // Swap: both stay; an inactive agent is ignored and gets 0.
  pos = {{0, 0}, {0, 1}};
  policy.Act({grid, pos, tgt, active}, actions);
  EXPECT_EQ(actions, (std::vector<int32_t>{0, 0}));
  active = {1, 0};
  policy.Act({grid, pos, tgt, active}, actions);
  EXPECT_EQ(actions, (std::vector<int32_t>{4, 0}));
}

TEST(Policies, RandomIsSeededAndFactoryChecksNames) {
  const Grid grid = Grid::FromString("...");
  std::vector<Pos> pos{{0, 0}, {0, 2}};
  std::vector<uint8_t> active{1, 1};
  auto a = MakePolicy("random", 4), b = MakePolicy("random", 4);
  std::vector<int32_t> x(2), y(2);
  bool varied = false;
  int32_t first = -1;
  for (int t = 0; t < 20; ++t) {
    a->Act({grid, pos, pos, active}, x);
    b->Act({grid, pos, pos, active}, y);
    EXPECT_EQ(x, y);
    for (int32_t v : x) {
      EXPECT_GE(v, 0);
      EXPECT_LT(v, kNumActions);
    }
    if (first >= 0 && x[0] != first) varied = true;
    first = x[0];
  }
  EXPECT_TRUE(varied);
  EXPECT_THROW(MakePolicy("greedy"), std::invalid_argument);
}

TEST(Policies, ShortestPathSolvesABottleneck) {
  // Two rooms joined by a one-cell corridor; block_both as in the paper's Bottleneck task.
  const Grid grid = Grid::FromString(
      ".........\n.........\n####.####\n####.####\n####.####\n.........\n.........");
  EnvConfig c;
  c.agents_xy = {{0, 1}, {6, 7}};
  c.targets_xy = {{{6, 2}}, {{0, 6}}};
  c.collision_system = CollisionSystem::kBlockBoth;
  c.on_target = OnTarget::kFinish;
  c.obs_radius = 2;
  c.max_episode_steps = 2 * 3 + 100;
  Environment env(grid, c);
  EnvBuffers b(2, 2);
  env.Reset(b.view());
  ShortestPathPolicy policy;
  std::vector<int32_t> actions(2);
  while (!env.done()) {
    const auto pos = env.positions(), tgt = env.targets();
    policy.Act({grid, pos, tgt, b.active}, actions);
    env.Step(actions, b.view());
  }
  // Both plans meet in the corridor and stay forever: the baseline's known failure mode.
  EXPECT_DOUBLE_EQ(env.metrics().csr, 0.0);
  EXPECT_EQ(env.elapsed_steps(), 106);
}

}  // namespace
}  // namespace srmt::env
