// The list of config keys with their rules, shared by the loader, the writer and Validate.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "common/config/config.hpp"

namespace srmt::config::detail {

// A rule returns the empty string when the value is allowed, else what is wrong with it.
template <typename T>
using Rule = std::function<std::string(const T&)>;

template <typename T>
Rule<T> AnyValue() {
  return [](const T&) { return std::string(); };
}

// Open or closed bounds: InRange(0.0, 1.0, true, false) is (0, 1].
template <typename T>
Rule<T> InRange(T lo, T hi, bool lo_open, bool hi_open) {
  return [=](const T& x) {
    const bool ok = (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    if (ok) return std::string();
    return fmt::format("must be in {}{}, {}{}, got {}", lo_open ? "(" : "[", lo, hi,
                       hi_open ? ")" : "]", x);
  };
}

template <typename T>
Rule<T> AtLeast(T lo) {
  return [=](const T& x) {
    return x >= lo ? std::string() : fmt::format("must be >= {}, got {}", lo, x);
  };
}

// 1..hi, for counts and sizes: the upper limit keeps a typo (1e9) from a bare bad_alloc.
template <typename T>
Rule<T> CountUpTo(T hi) {
  return [=](const T& x) {
    if (x >= T(1) && x <= hi) return std::string();
    return fmt::format("must be in [1, {}], got {}", hi, x);
  };
}

template <typename T>
Rule<T> Positive() {
  return
      [](const T& x) { return x > T(0) ? std::string() : fmt::format("must be > 0, got {}", x); };
}

inline Rule<std::string> OneOf(std::initializer_list<const char*> allowed) {
  std::vector<std::string> names(allowed.begin(), allowed.end());
  return [names](const std::string& x) {
    for (const auto& n : names) {
      if (x == n) return std::string();
    }
    return fmt::format("must be one of {}, got '{}'", fmt::join(names, ", "), x);
  };
}

inline Rule<std::string> NonEmpty() {
  return [](const std::string& x) {
    return x.empty() ? std::string("must not be empty") : std::string();
  };
}

template <typename V>
void VisitFields(ExperimentSection& c, V&& v) {
  v("name", c.name, NonEmpty());
  v("train_dir", c.train_dir, NonEmpty());
  v("seed", c.seed, AtLeast<int64_t>(0));
  v("train_for_env_steps", c.train_for_env_steps, Positive<int64_t>());
  v("train_for_seconds", c.train_for_seconds, Positive<int64_t>());
  v("save_every_sec", c.save_every_sec, Positive<int64_t>());
  v("keep_checkpoints", c.keep_checkpoints, AtLeast<int64_t>(1));
}

template <typename V>
void VisitFields(PpoSection& c, V&& v) {
  v("gamma", c.gamma, InRange(0.0, 1.0, true, false));
  v("gae_lambda", c.gae_lambda, InRange(0.0, 1.0, false, false));
  v("ppo_clip_ratio", c.ppo_clip_ratio, Positive<double>());
  v("ppo_clip_value", c.ppo_clip_value, Positive<double>());
  v("value_loss_coeff", c.value_loss_coeff, InRange(0.0, 1e6, false, false));
  v("exploration_loss_coeff", c.exploration_loss_coeff, InRange(0.0, 1e6, false, false));
  v("normalize_returns", c.normalize_returns, AnyValue<bool>());
  v("value_bootstrap", c.value_bootstrap, AnyValue<bool>());
  v("reward_scale", c.reward_scale, InRange(0.0, 1e6, true, false));
  v("reward_clip", c.reward_clip, Positive<double>());
}

template <typename V>
void VisitFields(OptimizerSection& c, V&& v) {
  v("optimizer", c.optimizer, OneOf({"adam"}));
  // Upper bounds: 1e308 once turned 9,574 weights into inf in one update (saved, exit 0).
  v("learning_rate", c.learning_rate, InRange(0.0, 1.0, true, false));
  v("lr_schedule", c.lr_schedule,
    OneOf({"constant", "kl_adaptive_minibatch", "kl_adaptive_epoch"}));
  v("lr_schedule_kl_threshold", c.lr_schedule_kl_threshold, Positive<double>());
  v("lr_adaptive_min", c.lr_adaptive_min, InRange(0.0, 1.0, true, false));
  v("lr_adaptive_max", c.lr_adaptive_max, InRange(0.0, 1.0, true, false));
  v("adam_eps", c.adam_eps, Positive<double>());
  v("adam_beta1", c.adam_beta1, InRange(0.0, 1.0, false, true));
  v("adam_beta2", c.adam_beta2, InRange(0.0, 1.0, false, true));
  v("max_grad_norm", c.max_grad_norm, InRange(0.0, 1e6, false, false));
}

template <typename V>
void VisitFields(SamplingSection& c, V&& v) {
  v("rollout", c.rollout, CountUpTo<int64_t>(100000));
  v("recurrence", c.recurrence, CountUpTo<int64_t>(100000));
  v("batch_size", c.batch_size, CountUpTo<int64_t>(int64_t(1) << 26));
  v("num_batches_per_epoch", c.num_batches_per_epoch, CountUpTo<int64_t>(100000));
  v("num_epochs", c.num_epochs, CountUpTo<int64_t>(10000));
  v("shuffle_minibatches", c.shuffle_minibatches, AnyValue<bool>());
  v("max_policy_lag", c.max_policy_lag, Positive<int64_t>());
  v("async_rl", c.async_rl, AnyValue<bool>());
  v("num_workers", c.num_workers, CountUpTo<int64_t>(4096));
  v("num_envs_per_worker", c.num_envs_per_worker, CountUpTo<int64_t>(65536));
  v("normalize_input", c.normalize_input, AnyValue<bool>());
  v("learner_threads", c.learner_threads, InRange<int64_t>(0, 1024, false, false));
  v("inference_threads", c.inference_threads, InRange<int64_t>(0, 1024, false, false));
  v("learner_chunk_rows", c.learner_chunk_rows,
    InRange<int64_t>(0, int64_t(1) << 26, false, false));
}

template <typename V>
void VisitFields(EnvSection& c, V&& v) {
  v("map_source", c.map_source, OneOf({"bottleneck", "benchmark", "map_list"}));
  v("bottleneck_min_length", c.bottleneck_min_length, CountUpTo<int64_t>(100000));
  v("bottleneck_max_length", c.bottleneck_max_length, CountUpTo<int64_t>(100000));
  v("benchmark", c.benchmark, AnyValue<std::string>());
  v("map_list", c.map_list, AnyValue<std::string>());
  v("map_name_pattern", c.map_name_pattern, AnyValue<std::string>());
  v("num_agents", c.num_agents, CountUpTo<int64_t>(1 << 20));
  v("obs_radius", c.obs_radius, CountUpTo<int64_t>(128));
  v("collision_system", c.collision_system, OneOf({"priority", "block_both", "soft"}));
  v("on_target", c.on_target, OneOf({"finish", "nothing", "restart"}));
  v("observation_type", c.observation_type, OneOf({"srmt", "default"}));
  v("reward", c.reward,
    OneOf({"sparse", "dense", "directional", "directional_negative", "moving_negative",
           "lifelong_path"}));
  v("max_episode_steps", c.max_episode_steps, CountUpTo<int64_t>(100000000));
  v("path_planner", c.path_planner, OneOf({"shortest", "follower"}));
  v("follower_static_cost", c.follower_static_cost, AnyValue<bool>());
  v("follower_dynamic_cost", c.follower_dynamic_cost, AnyValue<bool>());
  v("follower_reset_dynamic_cost", c.follower_reset_dynamic_cost, AnyValue<bool>());
}

template <typename V>
void VisitFields(ModelSection& c, V&& v) {
  v("preset", c.preset, OneOf({"bottleneck", "lifelong"}));
  v("core", c.core, OneOf({"srmt", "rmt", "attention", "empty", "gru"}));
  v("num_filters", c.num_filters, CountUpTo<int64_t>(4096));
  v("num_res_blocks", c.num_res_blocks, InRange<int64_t>(0, 256, false, false));
  v("hidden_size", c.hidden_size, CountUpTo<int64_t>(16384));
  v("num_heads", c.num_heads, CountUpTo<int64_t>(1024));
  v("history_len", c.history_len, InRange<int64_t>(0, 65536, false, false));
  v("max_position_embeddings", c.max_position_embeddings, CountUpTo<int64_t>(1 << 20));
  v("dropout", c.dropout, InRange(0.0, 1.0, false, true));
  v("compute", c.compute, OneOf({"fp32", "bf16"}));
}

// Sections in file order.
template <typename V>
void VisitSections(Config& c, V&& v) {
  v("experiment", c.experiment);
  v("ppo", c.ppo);
  v("optimizer", c.optimizer);
  v("sampling", c.sampling);
  v("env", c.env);
  v("model", c.model);
}

}  // namespace srmt::config::detail
