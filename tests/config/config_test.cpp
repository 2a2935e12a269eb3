// Experiment config: defaults, YAML loading, includes, overrides, errors naming their key.
#include "common/config/config.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "common/config/loader.hpp"

namespace srmt::config {
namespace {

namespace fs = std::filesystem;

// The message of the ConfigError thrown by f; fails the test when none is thrown.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return "";
}

std::string ErrorOfYaml(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  return ErrorOf([&] { LoadConfigString(yaml, overrides); });
}

class TempDir {
 public:
  TempDir() {
    path_ =
        fs::temp_directory_path() /
        ("srmt_config_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }

 private:
  fs::path path_;
};

TEST(Config, DefaultsAreTable1MapfAndSampleFactory) {
  const Config c;
  EXPECT_EQ(c.optimizer.learning_rate, 0.00013);
  EXPECT_EQ(c.optimizer.lr_schedule, "kl_adaptive_minibatch");
  EXPECT_EQ(c.optimizer.lr_schedule_kl_threshold, 0.008);
  EXPECT_EQ(c.optimizer.lr_adaptive_min, 1e-6);
  EXPECT_EQ(c.optimizer.lr_adaptive_max, 1e-2);
  EXPECT_EQ(c.optimizer.adam_eps, 1e-6);
  EXPECT_EQ(c.optimizer.adam_beta1, 0.9);
  EXPECT_EQ(c.optimizer.adam_beta2, 0.999);
  EXPECT_EQ(c.optimizer.max_grad_norm, 4.0);
  EXPECT_EQ(c.ppo.gamma, 0.9716);
  EXPECT_EQ(c.ppo.gae_lambda, 0.95);
  EXPECT_EQ(c.ppo.ppo_clip_ratio, 0.2);
  EXPECT_EQ(c.ppo.ppo_clip_value, 1.0);
  EXPECT_EQ(c.ppo.value_loss_coeff, 0.5);
  EXPECT_EQ(c.ppo.exploration_loss_coeff, 0.0156);
  EXPECT_EQ(c.sampling.rollout, 8);
  EXPECT_EQ(c.sampling.batch_size, 16384);
  EXPECT_EQ(c.sampling.num_epochs, 1);
  EXPECT_EQ(c.sampling.num_workers, 4);
  EXPECT_EQ(c.sampling.num_envs_per_worker, 4);
  EXPECT_EQ(c.env.max_episode_steps, 512);
  EXPECT_EQ(c.env.num_agents, 2);
  EXPECT_EQ(c.env.obs_radius, 2);  // 5x5 observation patch
  EXPECT_EQ(c.env.collision_system, "block_both");
  EXPECT_EQ(c.env.on_target, "finish");
  EXPECT_EQ(c.env.observation_type, "srmt");
  EXPECT_EQ(c.env.bottleneck_min_length, 3);
  EXPECT_EQ(c.env.bottleneck_max_length, 30);
  EXPECT_EQ(c.model.num_filters, 8);
  EXPECT_EQ(c.model.num_res_blocks, 1);
  EXPECT_EQ(c.model.hidden_size, 16);
  EXPECT_EQ(c.model.num_heads, 4);
  EXPECT_EQ(c.experiment.train_for_env_steps, 20'000'000);
  EXPECT_NO_THROW(Validate(c));
  EXPECT_EQ(LoadConfigString(""), c);
}

TEST(Config, LoadsYamlSectionsAndKeepsOtherDefaults) {
  const Config c = LoadConfigString(R"(
ppo:
  gamma: 0.99
  normalize_returns: true
experiment:
  name: run-1
  train_for_env_steps: 2e7
env:
  reward: dense
)");
  EXPECT_EQ(c.ppo.gamma, 0.99);
  EXPECT_TRUE(c.ppo.normalize_returns);
  EXPECT_EQ(c.experiment.name, "run-1");
  EXPECT_EQ(c.experiment.train_for_env_steps, 20'000'000);
  EXPECT_EQ(c.env.reward, "dense");
  EXPECT_EQ(c.ppo.gae_lambda, 0.95);
  EXPECT_EQ(c.optimizer.learning_rate, 0.00013);
}

TEST(Config, OverridesApplyAfterTheFile) {
  const Config c =
      LoadConfigString("ppo:\n  gamma: 0.99\n", {"ppo.gamma=0.9", "model.core=gru",
                                                 "env.benchmark=", "sampling.async_rl=true",
                                                 "optimizer.learning_rate=3e-4"});
  EXPECT_EQ(c.ppo.gamma, 0.9);
  EXPECT_EQ(c.model.core, "gru");
  EXPECT_EQ(c.env.benchmark, "");
  EXPECT_TRUE(c.sampling.async_rl);
  EXPECT_EQ(c.optimizer.learning_rate, 3e-4);
}

TEST(Config, LearnerThreadsAndChunkRows) {
  const Config defaults = LoadConfigString("");
  EXPECT_EQ(defaults.sampling.learner_threads, 0);  // the process's thread count, as before
  EXPECT_EQ(defaults.sampling.learner_chunk_rows, 0);
  EXPECT_EQ(defaults.sampling.inference_threads, 0);
  const Config c = LoadConfigString("sampling:\n  learner_threads: 2\n",
                                    {"sampling.learner_chunk_rows=64", "sampling.inference_threads=2"});
  EXPECT_EQ(c.sampling.learner_threads, 2);
  EXPECT_EQ(c.sampling.learner_chunk_rows, 64);
  EXPECT_EQ(c.sampling.inference_threads, 2);
  EXPECT_EQ(ErrorOfYaml("sampling:\n  learner_threads: -1\n"),
            "sampling.learner_threads: must be in [0, 1024], got -1");
  EXPECT_EQ(ErrorOfYaml("", {"sampling.learner_chunk_rows=-8"}),
            "sampling.learner_chunk_rows: must be in [0, 67108864], got -8");
}

TEST(Config, PresetSetsSizesAndExplicitSizesWin) {
  const Config lifelong = LoadConfigString("model:\n  preset: lifelong\n");
  EXPECT_EQ(lifelong.model.num_filters, 64);
  EXPECT_EQ(lifelong.model.num_res_blocks, 8);
  EXPECT_EQ(lifelong.model.hidden_size, 512);
  EXPECT_EQ(lifelong.model.num_heads, 8);
  const Config custom =
      LoadConfigString("model:\n  hidden_size: 32\n  preset: lifelong\n", {"model.num_heads=4"});
  EXPECT_EQ(custom.model.hidden_size, 32);  // given explicitly, before or after the preset
  EXPECT_EQ(custom.model.num_heads, 4);
  EXPECT_EQ(custom.model.num_filters, 64);
}

TEST(Config, ErrorsNameTheFullKey) {
  EXPECT_EQ(ErrorOfYaml("ppo:\n  gamma: 1.5\n"), "ppo.gamma: must be in (0, 1], got 1.5");
  EXPECT_EQ(ErrorOfYaml("ppo:\n  gama: 0.9\n"), "ppo.gama: unknown key");
  EXPECT_EQ(ErrorOfYaml("pppo:\n  gamma: 0.9\n").rfind("pppo: unknown section", 0), 0u);
  EXPECT_EQ(ErrorOfYaml("ppo: 3\n"), "ppo: must be a map of keys, got '3'");
  EXPECT_EQ(ErrorOfYaml("ppo:\n  gamma: fast\n"), "ppo.gamma: expected a number, got 'fast'");
  EXPECT_EQ(ErrorOfYaml("ppo:\n  gamma: .inf\n"), "ppo.gamma: must be finite, got '.inf'");
  EXPECT_EQ(ErrorOfYaml("sampling:\n  rollout: 8.5\n"),
            "sampling.rollout: expected an integer, got '8.5'");
  EXPECT_EQ(ErrorOfYaml("sampling:\n  rollout: 0\n"),
            "sampling.rollout: must be in [1, 100000], got 0");
  EXPECT_EQ(ErrorOfYaml("ppo:\n  normalize_returns: maybe\n"),
            "ppo.normalize_returns: expected true or false, got 'maybe'");
  EXPECT_EQ(ErrorOfYaml("env:\n  reward: shiny\n"),
            "env.reward: must be one of sparse, dense, directional, directional_negative, "
            "moving_negative, lifelong_path, got 'shiny'");
  EXPECT_EQ(ErrorOfYaml("env:\n  collision_system: [a, b]\n"),
            "env.collision_system: expected a string, got a list");
  EXPECT_EQ(ErrorOfYaml("model:\n  preset: huge\n"),
            "model.preset: must be one of bottleneck, lifelong, got 'huge'");
  EXPECT_EQ(ErrorOfYaml("optimizer:\n  adam_beta1: 1.0\n"),
            "optimizer.adam_beta1: must be in [0, 1), got 1");
  EXPECT_EQ(ErrorOfYaml("experiment:\n  name: ''\n"), "experiment.name: must not be empty");
  // Rates and scales have upper bounds (1e308 once turned weights into inf, exit 0).
  EXPECT_EQ(ErrorOfYaml("optimizer:\n  learning_rate: 1e308\n"),
            "optimizer.learning_rate: must be in (0, 1], got 1e+308");
  EXPECT_EQ(ErrorOfYaml("ppo:\n  reward_scale: 1e9\n"),
            "ppo.reward_scale: must be in (0, 1000000], got 1000000000");
}

// Sizes a typo or a hostile file makes huge are refused naming the key and the limit, before
// anything is allocated; so are a repeated key and a folder given as a config file.
TEST(Config, SizesHaveLimitsAndKeysAreSaidOnce) {
  EXPECT_EQ(ErrorOfYaml("sampling:\n  num_envs_per_worker: 100000000\n"),
            "sampling.num_envs_per_worker: must be in [1, 65536], got 100000000");
  EXPECT_EQ(ErrorOfYaml("model:\n  max_position_embeddings: 1000000000\n"),
            "model.max_position_embeddings: must be in [1, 1048576], got 1000000000");
  EXPECT_EQ(ErrorOfYaml("env:\n  obs_radius: 1000000000\n"),
            "env.obs_radius: must be in [1, 128], got 1000000000");
  EXPECT_EQ(ErrorOfYaml("env:\n  bottleneck_max_length: 1000000000\n"),
            "env.bottleneck_max_length: must be in [1, 100000], got 1000000000");
  EXPECT_EQ(ErrorOfYaml("model:\n  hidden_size: 3000000000\n").find("-1294967296"),
            std::string::npos);
  EXPECT_NE(ErrorOfYaml("ppo:\n  gamma: 0.9\n  gamma: 0.99\n").find("duplicate key 'ppo.gamma'"),
            std::string::npos);
  EXPECT_NE(
      ErrorOfYaml("ppo:\n  gamma: 0.9\nppo:\n  gae_lambda: 0.9\n").find("duplicate key 'ppo'"),
      std::string::npos);
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_NE(ErrorOf([&] { LoadConfigFile(dir.string(), {}); }).find("is a folder"),
            std::string::npos);
  EXPECT_NE(ErrorOfYaml("base: " + dir.string() + "\n").find("is a folder"), std::string::npos);
}

TEST(Config, RelationsBetweenKeysNameTheKey) {
  EXPECT_EQ(ErrorOfYaml("sampling:\n  batch_size: 1001\n"),
            "sampling.batch_size: must be a multiple of sampling.rollout (8), got 1001");
  EXPECT_EQ(ErrorOfYaml("sampling:\n  recurrence: 3\n"),
            "sampling.recurrence: must divide sampling.rollout (8), got 3");
  EXPECT_EQ(ErrorOfYaml("optimizer:\n  lr_adaptive_max: 1e-7\n"),
            "optimizer.lr_adaptive_max: must be >= optimizer.lr_adaptive_min (1e-06), got 1e-07");
  EXPECT_EQ(ErrorOfYaml("env:\n  bottleneck_min_length: 40\n"),
            "env.bottleneck_max_length: must be >= env.bottleneck_min_length (40), got 30");
  EXPECT_EQ(ErrorOfYaml("env:\n  map_source: benchmark\n"),
            "env.benchmark: must be set when env.map_source is benchmark");
  EXPECT_EQ(ErrorOfYaml("env:\n  map_source: map_list\n"),
            "env.map_list: must be set when env.map_source is map_list");
  EXPECT_EQ(
      ErrorOfYaml("env:\n  map_name_pattern: 'mazes-(['\n").rfind("env.map_name_pattern: ", 0), 0u);
  EXPECT_EQ(ErrorOfYaml("model:\n  history_len: 20\n  max_position_embeddings: 21\n"),
            "model.max_position_embeddings: must be >= model.history_len + 2 (22), got 21");
  EXPECT_EQ(ErrorOfYaml("model:\n  num_heads: 3\n"),
            "model.num_heads: must divide model.hidden_size (16), got 3");
}

TEST(Config, BadOverridesNameTheKey) {
  EXPECT_EQ(ErrorOfYaml("", {"ppo.gamma=2"}), "ppo.gamma: must be in (0, 1], got 2");
  EXPECT_EQ(ErrorOfYaml("", {"ppo.gamma"}), "override 'ppo.gamma': expected section.key=value");
  EXPECT_EQ(ErrorOfYaml("", {"gamma=0.9"}), "gamma: an override names section.key");
  EXPECT_EQ(ErrorOfYaml("", {"ppo.x.y=1"}), "ppo.x.y: an override names section.key");
  EXPECT_EQ(ErrorOfYaml("", {"ppo.gamma_typo=0.9"}), "ppo.gamma_typo: unknown key");
  EXPECT_EQ(ErrorOfYaml("", {"env.num_agents=[1"}).rfind("override env.num_agents: YAML error", 0),
            0u);
}

TEST(Config, YamlSyntaxErrorsAndMissingFiles) {
  EXPECT_EQ(ErrorOfYaml("ppo: [\n").rfind("config: YAML error at line", 0), 0u);
  EXPECT_EQ(ErrorOfYaml("- a\n- b\n"), "config: the top level must be a map of sections");
  const std::string missing = ErrorOf([] { LoadConfigFile("/nonexistent/srmt.yaml"); });
  EXPECT_EQ(missing, "/nonexistent/srmt.yaml: cannot open config file");
}

TEST(Config, BaseIncludesMergeDeeplyAndDetectCycles) {
  TempDir dir;
  dir.Write("base.yaml", "ppo:\n  gamma: 0.5\n  gae_lambda: 0.9\nenv:\n  reward: dense\n");
  dir.Write("mid.yaml", "base: base.yaml\nppo:\n  gamma: 0.6\n");
  const fs::path top = dir.Write("top.yaml", "base: mid.yaml\nenv:\n  num_agents: 4\n");
  const Config c = LoadConfigFile(top, {"ppo.gae_lambda=0.8"});
  EXPECT_EQ(c.ppo.gamma, 0.6);
  EXPECT_EQ(c.ppo.gae_lambda, 0.8);
  EXPECT_EQ(c.env.reward, "dense");
  EXPECT_EQ(c.env.num_agents, 4);

  dir.Write("a.yaml", "base: b.yaml\n");
  const fs::path b = dir.Write("b.yaml", "base: a.yaml\n");
  EXPECT_EQ(ErrorOf([&] { LoadConfigFile(b); }).rfind("base: include cycle ", 0), 0u);
  const fs::path bad = dir.Write("bad.yaml", "base: missing.yaml\n");
  EXPECT_NE(ErrorOf([&] { LoadConfigFile(bad); }).find("missing.yaml: cannot open config file"),
            std::string::npos);
  // An error inside an included file still names the key.
  dir.Write("wrong.yaml", "ppo:\n  gamma: -1\n");
  const fs::path inc = dir.Write("inc.yaml", "base: wrong.yaml\n");
  EXPECT_EQ(ErrorOf([&] { LoadConfigFile(inc); }), "ppo.gamma: must be in (0, 1], got -1");
}

TEST(Config, YamlRoundTrips) {
  Config c;
  c.ppo.gamma = 0.9756;
  c.optimizer.learning_rate = 0.00022;
  c.env.map_source = "map_list";
  c.env.map_list = "learn-to-follow/training-maps.yaml";
  c.env.map_name_pattern = "mazes-.+";
  c.env.benchmark = "";
  c.experiment.name = "a-name_with.dots";  // names are restricted (BadExperimentName)
  c.model.core = "rmt";
  c.sampling.shuffle_minibatches = true;
  c.experiment.train_for_env_steps = 1'000'000'000;
  const std::string yaml = ToYaml(c);
  EXPECT_EQ(LoadConfigString(yaml), c) << yaml;
  EXPECT_NE(yaml.find("gamma: 0.9756"), std::string::npos) << yaml;
  EXPECT_EQ(LoadConfigString(ToYaml(Config{})), Config{});
}

TEST(Config, PaperRunConfigsHaveTable1Values) {
  const fs::path dir = SRMT_DEPLOY_CONFIGS;
  const Config b = LoadConfigFile(dir / "bottleneck-directional_negative-gru.yaml");
  EXPECT_EQ(b.env.reward, "directional_negative");
  EXPECT_EQ(b.model.core, "gru");
  EXPECT_EQ(b.model.hidden_size, 16);  // Table 1 GRU hidden size
  EXPECT_EQ(b.experiment.name, "bottleneck-directional_negative-gru");
  EXPECT_EQ(b.optimizer.learning_rate, 0.00013);
  EXPECT_EQ(b.ppo.gamma, 0.9716);

  const Config l = LoadConfigFile(dir / "lifelong-mazes.yaml");
  EXPECT_EQ(l.optimizer.learning_rate, 0.00022);
  EXPECT_EQ(l.optimizer.lr_schedule, "constant");
  EXPECT_EQ(l.ppo.gamma, 0.9756);
  EXPECT_EQ(l.ppo.exploration_loss_coeff, 0.023);
  EXPECT_EQ(l.sampling.num_workers, 8);
  EXPECT_EQ(l.env.num_agents, 64);
  EXPECT_EQ(l.env.obs_radius, 5);  // 11x11
  EXPECT_EQ(l.env.on_target, "restart");
  EXPECT_EQ(l.env.collision_system, "soft");
  EXPECT_EQ(l.model.hidden_size, 512);
  EXPECT_EQ(l.model.num_res_blocks, 8);
  EXPECT_EQ(l.model.num_filters, 64);
  EXPECT_EQ(l.model.num_heads, 8);
  // Its map list is the 40 training mazes, all matched by the pattern.
  const YAML::Node maps = YAML::LoadFile((fs::path(SRMT_DATA_DIR) / l.env.map_list).string());
  const std::regex pattern(l.env.map_name_pattern);
  int matched = 0;
  for (const auto& m : maps) matched += std::regex_match(m.first.as<std::string>(), pattern);
  EXPECT_EQ(matched, 40);
}

TEST(Config, EveryDeployConfigLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(SRMT_DEPLOY_CONFIGS)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Config c = LoadConfigFile(entry.path());
    EXPECT_EQ(LoadConfigString(ToYaml(c)), c);
    ++count;
  }
  EXPECT_GE(count, 26);  // 5 rewards x 5 cores, lifelong-mazes (and their bases)
}

// A "billion laughs" config (ten levels of aliases, each ten times the one below: 10^10 nodes
// once expanded, 600 bytes) is refused at once, not walked for minutes; a small alias works.
TEST(Config, NestedAliasesAreRefusedQuicklyAndSmallOnesWork) {
  std::string yaml = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 10; ++i) {
    yaml += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int j = 0; j < 10; ++j) yaml += (j ? ", *a" : "*a") + std::to_string(i - 1);
    yaml += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string error = ErrorOfYaml(yaml);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(error.find("more than 100000 YAML nodes once aliases are expanded"), std::string::npos)
      << error;
  EXPECT_LT(seconds, 2.0);
  const srmt::config::Config c =
      srmt::config::LoadConfigString("ppo: &p\n  gamma: 0.9\nexperiment:\n  seed: 3\n");
  EXPECT_DOUBLE_EQ(c.ppo.gamma, 0.9);
}

}  // namespace
}  // namespace srmt::config
