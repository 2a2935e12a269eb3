// Behaviour cloning of a planner into the SRMT policy.
#include "learner/trainer/behaviour_cloning.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/config/resolve.hpp"
#include "common/nn/params.hpp"
#include "common/model/agent_memory.hpp"
#include "common/model/checkpoint.hpp"
#include "common/model/model.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/env/policies.hpp"
#include "learner/trainer/learner_loop.hpp"

namespace srmt::learner {
namespace {

// One environment with its buffers and its expert.
struct ExpertEnv {
  std::unique_ptr<env::Environment> env;
  std::unique_ptr<env::EnvBuffers> buffers;
  std::unique_ptr<env::Policy> expert;
  env::PolicyView view;
  uint64_t episodes = 0;
};

}  // namespace

BehaviourCloningResult RunBehaviourCloning(const BehaviourCloningOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const config::Config& cfg = o.config;
  config::Validate(cfg);
  if (o.num_envs < 1) throw std::invalid_argument("bc: num_envs must be >= 1");
  if (o.rollout < 1) throw std::invalid_argument("bc: rollout must be >= 1");
  if (o.epochs < 1) throw std::invalid_argument("bc: epochs must be >= 1");
  if (!(o.learning_rate > 0)) throw std::invalid_argument("bc: learning_rate must be > 0");
  env::MakePolicy(o.expert);  // names the expert now
  const model::ModelConfig mc = config::ModelConfigFrom(cfg);
  model::SrmtModel<float> model(mc);
  const uint64_t seed = uint64_t(cfg.experiment.seed);
  model.InitWeights(seed);
  if (!o.init_weights.empty()) {
    model.params() = model::LoadParamsFor<float>(o.init_weights, mc, "bc: --init-weights");
  }
  nn::Adam<float> adam(int64_t(model.params().size()));
  nn::AdamConfig adam_cfg;
  adam_cfg.lr = o.learning_rate;
  adam_cfg.beta1 = cfg.optimizer.adam_beta1;
  adam_cfg.beta2 = cfg.optimizer.adam_beta2;
  adam_cfg.eps = cfg.optimizer.adam_eps;
  std::mt19937_64 dropout_rng(seed);

  const auto source = env::EpisodeSourceFrom(cfg.env);
  const int E = o.num_envs, A = int(cfg.env.num_agents), H = mc.hidden_size, L = mc.history_len;
  const int R = o.rollout, K = mc.num_actions;
  const int64_t rows = int64_t(E) * A;
  std::vector<ExpertEnv> envs(static_cast<size_t>(E));
  auto new_episode = [&](int e) {
    ExpertEnv& x = envs[size_t(e)];
    const uint64_t episode_seed = util::DeriveSeed(seed, uint64_t(e) << 32 | x.episodes++);
    env::Episode ep = source->Make(episode_seed);
    ep.config.obs_radius = mc.obs_size / 2;
    x.env = std::make_unique<env::Environment>(std::move(ep.grid), ep.config);
    if (x.env->num_agents() != A) {
      throw std::invalid_argument(
          fmt::format("bc: episode has {} agents, env.num_agents is {}", x.env->num_agents(), A));
    }
    x.buffers = std::make_unique<env::EnvBuffers>(A, x.env->obs_radius());
    x.env->Reset(episode_seed, x.buffers->view());
    x.expert = env::MakePolicy(o.expert, episode_seed);
    x.expert->Reset(episode_seed);
  };
  for (int e = 0; e < E; ++e) new_episode(e);
  model::AgentMemory memory(E, A, H, L);
  const size_t per_obs = envs[0].env->obs_floats_per_agent();

  // One collection: R steps of every row, laid out step-major as the model's batch.
  const int64_t n = int64_t(R) * rows;
  std::vector<float> obs(static_cast<size_t>(n) * per_obs), mem(static_cast<size_t>(n) * H),
      hist(static_cast<size_t>(n) * L * H);
  std::vector<uint8_t> first(static_cast<size_t>(n));
  std::vector<int32_t> group(static_cast<size_t>(n)), action(static_cast<size_t>(n));
  std::vector<float> reward(static_cast<size_t>(n)), value(static_cast<size_t>(n)),
      ret(static_cast<size_t>(n));
  std::vector<uint8_t> ended(static_cast<size_t>(n));
  for (int64_t t = 0; t < R; ++t) {
    for (int64_t r = 0; r < rows; ++r) group[size_t(t * rows + r)] = int32_t(t * E + r / A);
  }
  std::vector<float> new_mem(static_cast<size_t>(rows) * H), enc(static_cast<size_t>(rows) * H);
  std::vector<int32_t> acts(static_cast<size_t>(A));

  BehaviourCloningResult result;
  double throughput_sum = 0.0;
  int64_t finished = 0;
  const float gamma = float(cfg.ppo.gamma);
  auto last_progress = start;
  while (result.samples < o.max_env_steps) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (o.max_seconds > 0 && elapsed >= o.max_seconds) break;
    if (o.stop && o.stop->load()) break;
    for (int t = 0; t < R; ++t) {
      // This step's rows of the collection are the model's inference batch as well.
      const size_t base = size_t(t) * size_t(rows);
      float* step_obs = obs.data() + base * per_obs;
      for (int e = 0; e < E; ++e) {
        const auto& src = envs[size_t(e)].buffers->observations;
        std::copy(src.begin(), src.end(), step_obs + size_t(e) * A * per_obs);
      }
      std::copy(memory.memory().begin(), memory.memory().end(), mem.begin() + long(base * H));
      std::copy(memory.history().begin(), memory.history().end(),
                hist.begin() + long(base * L * H));
      std::copy(memory.first_step().begin(), memory.first_step().end(), first.begin() + long(base));
      model.Infer(memory.Batch(step_obs),
                  {nullptr, value.data() + base, new_mem.data(), enc.data()});
      for (int e = 0; e < E; ++e) {
        ExpertEnv& x = envs[size_t(e)];
        x.expert->Act(x.view.Read(*x.env), acts);
        x.env->Step(acts, x.buffers->view());
        for (int a = 0; a < A; ++a) {
          const size_t k = base + size_t(e) * A + size_t(a);
          action[k] = acts[size_t(a)];
          reward[k] = x.buffers->rewards[size_t(a)];
          ended[k] = x.env->done() ? 1 : 0;
        }
      }
      memory.Update(new_mem, enc);
      for (int e = 0; e < E; ++e) {
        if (!envs[size_t(e)].env->done()) continue;
        throughput_sum += envs[size_t(e)].env->metrics().avg_throughput;
        ++finished;
        new_episode(e);
        memory.StartEpisode(e);
      }
    }
    // n-step returns under the expert, bootstrapped from the model's value at the last step (and
    // at an episode's truncation).
    for (int64_t r = 0; r < rows; ++r) {
      float g = value[size_t((R - 1) * rows + r)];
      for (int t = R - 1; t >= 0; --t) {
        const size_t k = size_t(t * rows + r);
        if (ended[k]) g = value[k];
        g = reward[k] + gamma * g;
        ret[k] = g;
      }
    }
    const model::StepBatch<float> batch{
        n,          obs.data(),     mem.data(), hist.data(), first.data(),
        mem.data(), int64_t(R) * E, A,          group.data()};
    for (int epoch = 0; epoch < o.epochs; ++epoch) {
      double ce_sum = 0.0;
      int64_t correct = 0;
      std::mutex stats_mu;
      model.ZeroGrads();
      const float inv_n = 1.0f / float(n);
      model.TrainStep(
          batch,
          [&](int64_t row0, int64_t cnt, const float* lg, const float* val, float* dl, float* dv) {
            double ce = 0.0;
            int64_t ok = 0;
            for (int64_t i = 0; i < cnt; ++i) {
              const float* l = lg + i * K;
              float* d = dl + i * K;
              const int32_t target = action[size_t(row0 + i)];
              const float mx = *std::max_element(l, l + K);
              double z = 0.0;
              for (int k = 0; k < K; ++k) z += std::exp(double(l[k] - mx));
              int best = 0;
              for (int k = 0; k < K; ++k) {
                const double p = std::exp(double(l[k] - mx)) / z;
                d[k] = float(p - (k == target ? 1.0 : 0.0)) * inv_n;
                if (l[k] > l[best]) best = k;
              }
              ce += -(double(l[target] - mx) - std::log(z));
              ok += best == target;
              const float err = val[i] - ret[size_t(row0 + i)];
              dv[i] = float(o.value_loss_coeff) * err * inv_n;
            }
            std::lock_guard lock(stats_mu);
            ce_sum += ce;
            correct += ok;
          },
          /*dropout=*/true, &dropout_rng);
      if (epoch == 0) {
        result.loss = ce_sum / double(n);
        result.accuracy = double(correct) / double(n);
      }
      const int64_t active = model.trainable_prefix();
      const double norm = o.max_grad_norm > 0
                              ? nn::clip_grad_norm(model.grads().data(), active, o.max_grad_norm)
                              : 0.0;
      if (!std::isfinite(norm)) throw std::runtime_error("bc: gradient is not finite");
      adam.Step(model.params().data(), model.grads().data(), active, adam_cfg);
      ++result.updates;
    }
    result.samples += n;
    result.expert_throughput = finished > 0 ? throughput_sum / double(finished) : 0.0;
    const auto now = Clock::now();
    if (o.progress &&
        std::chrono::duration<double>(now - last_progress).count() >= o.progress_every_s) {
      last_progress = now;
      const double s = std::chrono::duration<double>(now - start).count();
      fmt::print(*o.progress,
                 "[bc {:6.0f}s] samples {:>10} | {:>6.0f} samples/s | cross-entropy {:.3f} | "
                 "expert actions matched {:.3f} | expert throughput {:.3f} ({} ep)\n",
                 s, result.samples, double(result.samples) / s, result.loss, result.accuracy,
                 result.expert_throughput, finished);
      o.progress->flush();
    }
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!o.out.empty()) {
    model::SaveCheckpoint(model, o.out,
                          {{"bc_expert", o.expert},
                           {"bc_samples", std::to_string(result.samples)},
                           {"bc_accuracy", fmt::format("{:.4f}", result.accuracy)}});
  }
  return result;
}

}  // namespace srmt::learner
