// The experiment config: plain structs with the paper's Table 1 and Sample Factory defaults.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace srmt::config {

// Thrown for any invalid config; the message starts with the full key, e.g.
// "ppo.gamma: must be in (0, 1], got 1.5".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a run lives and how long it lasts.
struct ExperimentSection {
  std::string name = "srmt";
  std::string train_dir = "train_dir";
  int64_t seed = 42;                           // reference training_config.py
  int64_t train_for_env_steps = 20'000'000;    // Table 1, MAPF
  int64_t train_for_seconds = 10'000'000'000;  // SF default (no limit)
  int64_t save_every_sec = 60;                 // reference
  int64_t keep_checkpoints = 2;                // SF default

  friend bool operator==(const ExperimentSection&, const ExperimentSection&) = default;
};

// PPO losses, GAE and returns (names as Sample Factory's cfg.py).
struct PpoSection {
  double gamma = 0.9716;  // Table 1
  double gae_lambda = 0.95;
  double ppo_clip_ratio = 0.2;
  double ppo_clip_value = 1.0;  // SF default
  double value_loss_coeff = 0.5;
  double exploration_loss_coeff = 0.0156;  // Table 1 entropy coefficient
  bool normalize_returns = false;          // reference (SF default true)
  bool value_bootstrap = true;             // reference (SF default false)
  double reward_scale = 1.0;               // SF default
  double reward_clip = 1000.0;             // SF default

  friend bool operator==(const PpoSection&, const PpoSection&) = default;
};

// Adam, gradient clipping and the learning-rate schedule.
struct OptimizerSection {
  std::string optimizer = "adam";
  double learning_rate = 0.00013;                     // Table 1
  std::string lr_schedule = "kl_adaptive_minibatch";  // Table 1 "Adaptive KL", reference
  double lr_schedule_kl_threshold = 0.008;
  double lr_adaptive_min = 1e-6;
  double lr_adaptive_max = 1e-2;
  double adam_eps = 1e-6;
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double max_grad_norm = 4.0;  // 0 disables clipping

  friend bool operator==(const OptimizerSection&, const OptimizerSection&) = default;
};

// Experience collection and minibatching.
struct SamplingSection {
  int64_t rollout = 8;     // Table 1 recurrence rollout
  int64_t recurrence = 1;  // reference (bottleneck)
  int64_t batch_size = 16384;
  int64_t num_batches_per_epoch = 16;  // reference
  int64_t num_epochs = 1;
  bool shuffle_minibatches = false;
  int64_t max_policy_lag = 1;  // reference (SF default 1000)
  bool async_rl = false;       // reference
  int64_t num_workers = 4;
  int64_t num_envs_per_worker = 4;
  bool normalize_input = false;  // reference
  // Threads of the learner's SGD step: the minibatch's rows in this many shares, their
  // gradients summed in share order, so the arithmetic follows this value, not the machine.
  // 0: the process's thread count (--threads, default 1).
  int64_t learner_threads = 0;
  // Rows per forward/backward chunk of that step; each chunk's gradients add to its share's
  // in order, so this too is part of the arithmetic. Small chunks (64) keep a small model's
  // activations in cache. 0: as many as fit the model's activation bound (AutoChunkRows).
  int64_t learner_chunk_rows = 0;
  // Threads of each rollout worker's inference: its rows in this many shares (the kernels'
  // blocking follows a share's rows, so values agree across counts only up to rounding).
  // More threads than cores pays when the workers wait at different times. 0: the process's
  // thread count.
  int64_t inference_threads = 0;

  friend bool operator==(const SamplingSection&, const SamplingSection&) = default;
};

// The environment, as plain values (validated here, interpreted by env_server).
struct EnvSection {
  std::string map_source = "bottleneck";  // bottleneck | benchmark | map_list
  int64_t bottleneck_min_length = 3;      // corridor lengths drawn from [min, max]
  int64_t bottleneck_max_length = 30;
  std::string benchmark;  // map_source benchmark: e.g. pogema-benchmark/02-mazes-mapf.yaml
  std::string map_list;   // map_source map_list: e.g. learn-to-follow/training-maps.yaml
  std::string map_name_pattern = ".*";  // regex over the map names of the list
  int64_t num_agents = 2;
  int64_t obs_radius = 2;
  std::string collision_system = "block_both";  // priority | block_both | soft
  std::string on_target = "finish";             // finish | nothing | restart
  std::string observation_type = "srmt";        // srmt (Follower preprocessing) | default
  // sparse | dense | directional | directional_negative | moving_negative | lifelong_path
  std::string reward = "sparse";
  int64_t max_episode_steps = 512;
  // The path channel and path rewards: shortest (BFS) or follower (SRMT-FlwrPlan: Follower's
  // planner with its three switches).
  std::string path_planner = "shortest";
  bool follower_static_cost = true;
  bool follower_dynamic_cost = true;
  bool follower_reset_dynamic_cost = true;

  friend bool operator==(const EnvSection&, const EnvSection&) = default;
};

// The policy network: a preset sets the sizes, which keys given explicitly override.
struct ModelSection {
  std::string preset = "bottleneck";  // bottleneck | lifelong
  std::string core = "srmt";          // srmt | rmt | attention | empty | gru
  int64_t num_filters = 8;            // ResNet filters F
  int64_t num_res_blocks = 1;         // k
  int64_t hidden_size = 16;           // H (encoder MLP, attention, GRU hidden)
  int64_t num_heads = 4;
  int64_t history_len = 8;                  // encoder outputs kept in the FIFO history
  int64_t max_position_embeddings = 16384;  // rows of core.wpe, as the reference
  double dropout = 0.1;                     // GPT-2 dropout, training only
  std::string compute = "fp32";             // fp32 | bf16: the encoder's Winograd products

  friend bool operator==(const ModelSection&, const ModelSection&) = default;
};

struct Config {
  ExperimentSection experiment;
  PpoSection ppo;
  OptimizerSection optimizer;
  SamplingSection sampling;
  EnvSection env;
  ModelSection model;

  friend bool operator==(const Config&, const Config&) = default;
};

// Sets the sizes of a preset: bottleneck F=8 k=1 H=16 4 heads; lifelong F=64 k=8 H=512 8 heads
// (Table 1). Throws ConfigError naming model.preset for an unknown preset.
void ApplyModelPreset(ModelSection& model, const std::string& preset);

// Checks every value and the relations between values; throws ConfigError naming the key.
void Validate(const Config& config);

// Why `name` cannot name an experiment ("" when it can): 1 to 100 characters of A-Z a-z 0-9
// . _ -, not starting with '.' or '-'. The name goes into run folder names (runs/<name>-<time>)
// and DDS samples; "../escape" once put a run folder outside runs/, a '/' or a newline into
// folder names.
std::string BadExperimentName(const std::string& name);

}  // namespace srmt::config
