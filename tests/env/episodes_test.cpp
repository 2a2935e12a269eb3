// Training episode sources: the map-list source of the lifelong config (the learn-to-follow
// mazes) and the errors for bad env settings.
#include "env_server/env/episodes.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "common/config/loader.hpp"
#include "env_server/env/environment.hpp"

namespace srmt::env {
namespace {

config::Config LifelongConfig() {
  return config::LoadConfigFile(std::string(SRMT_SOURCE_DIR) +
                                "/deploy/configs/lifelong-mazes.yaml");
}

TEST(MapListEpisodes, LifelongConfigDrawsTheFortyMazes) {
  const config::Config cfg = LifelongConfig();
  auto source = EpisodeSourceFrom(cfg.env);
  auto* maps = dynamic_cast<MapListEpisodes*>(source.get());
  ASSERT_NE(maps, nullptr);
  EXPECT_EQ(maps->num_maps(), 40u);
  for (size_t i = 0; i < maps->num_maps(); ++i)
    EXPECT_EQ(maps->map_name(i).rfind("mazes-", 0), 0u) << maps->map_name(i);

  std::set<uint64_t> grids;
  for (uint64_t seed = 0; seed < 64; ++seed) {
    Episode ep = source->Make(seed);
    EXPECT_EQ(ep.config.seed, seed);
    EXPECT_EQ(ep.config.num_agents, 64);
    EXPECT_TRUE(ep.config.agents_xy.empty());  // placed by the environment from the seed
    grids.insert(ep.grid.Hash());
    if (seed < 4) {
      env::Environment e(ep.grid, ep.config);
      EXPECT_EQ(e.num_agents(), 64);
      EXPECT_EQ(e.window(), 11);
    }
  }
  EXPECT_GT(grids.size(), 20u);  // 64 draws over 40 maps

  // Deterministic in the seed: the same map and the same placing.
  Episode a = source->Make(7), b = source->Make(7);
  EXPECT_EQ(a.grid, b.grid);
  env::Environment ea(a.grid, a.config), eb(b.grid, b.config);
  EXPECT_EQ(ea.positions(), eb.positions());
}

TEST(MapListEpisodes, BadSettingsNameTheKey) {
  config::Config cfg = LifelongConfig();
  cfg.env.map_name_pattern = "no-such-map-.*";
  try {
    EpisodeSourceFrom(cfg.env);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.map_name_pattern"), std::string::npos) << e.what();
  }
  cfg = LifelongConfig();
  cfg.env.map_list = "learn-to-follow/does-not-exist.yaml";
  try {
    EpisodeSourceFrom(cfg.env);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.map_list"), std::string::npos) << e.what();
  }
  cfg = LifelongConfig();
  cfg.env.map_source = "benchmark";
  EXPECT_THROW(EpisodeSourceFrom(cfg.env), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::env
