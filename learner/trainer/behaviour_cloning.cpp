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
#include "common/model/agent_memory.hpp"
#include "common/model/checkpoint.hpp"
#include "common/model/model.hpp"
#include "common/nn/params.hpp"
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

// The loss of one block of rows: cross-entropy to the expert's action and the value's squared
// error to the n-step return, with their gradients (each scaled by 1 / n); the block's summed
// cross-entropy and matched actions are added to `ce_sum` and `correct`.
struct CloningLoss {
  const int32_t* action;
  const float* ret;
  int K;
  float inv_n;
  float value_loss_coeff;

  void operator()(int64_t row0, int64_t cnt, const float* lg, const float* val, float* dl,
                  float* dv, double& ce_sum, int64_t& correct) const {
    for (int64_t i = 0; i < cnt; ++i) {
      const float* l = lg + i * K;
      float* d = dl + i * K;
      const int32_t target = action[row0 + i];
      const float mx = *std::max_element(l, l + K);
      double z = 0.0;
      for (int k = 0; k < K; ++k) z += std::exp(double(l[k] - mx));
      int best = 0;
      for (int k = 0; k < K; ++k) {
        const double p = std::exp(double(l[k] - mx)) / z;
        d[k] = float(p - (k == target ? 1.0 : 0.0)) * inv_n;
        if (l[k] > l[best]) best = k;
      }
      ce_sum += -(double(l[target] - mx) - std::log(z));
      correct += best == target;
      const float err = val[i] - ret[row0 + i];
      dv[i] = value_loss_coeff * err * inv_n;
    }
  }
};

void CheckOptions(const BehaviourCloningOptions& o) {
  config::Validate(o.config);
  if (o.num_envs < 1) throw std::invalid_argument("bc: num_envs must be >= 1");
  if (o.rollout < 1) throw std::invalid_argument("bc: rollout must be >= 1");
  if (o.epochs < 1) throw std::invalid_argument("bc: epochs must be >= 1");
  if (!(o.learning_rate > 0)) throw std::invalid_argument("bc: learning_rate must be > 0");
  if (o.dagger && !(o.dagger_ramp >= 0 && o.dagger_ramp <= 1)) {
    throw std::invalid_argument("bc: dagger_ramp must be in [0, 1]");
  }
  env::MakePolicy(o.expert);  // names the expert now
}

// One cloning run: the expert drives every environment, the model's inference batch of each
// step is kept as the training batch, and after every R steps the model takes `epochs` steps
// on it.
class BehaviourCloning {
  using Clock = std::chrono::steady_clock;

 public:
  explicit BehaviourCloning(const BehaviourCloningOptions& o)
      : o_((CheckOptions(o), o)),
        cfg_(o.config),
        mc_(config::ModelConfigFrom(cfg_)),
        model_(mc_),
        seed_(uint64_t(cfg_.experiment.seed)),
        dropout_rng_(seed_),
        act_rng_(util::DeriveSeed(seed_, 0xDA66E5)),
        source_(env::EpisodeSourceFrom(cfg_.env)),
        E_(o.num_envs),
        A_(int(cfg_.env.num_agents)),
        H_(mc_.hidden_size),
        L_(mc_.history_len),
        R_(o.rollout),
        rows_(int64_t(E_) * A_),
        n_(int64_t(R_) * rows_),
        envs_(static_cast<size_t>(E_)),
        memory_(E_, A_, H_, L_) {
    model_.InitWeights(seed_);
    if (!o.init_weights.empty()) {
      model_.params() = model::LoadParamsFor<float>(o.init_weights, mc_, "bc: --init-weights");
    }
    adam_ = std::make_unique<nn::Adam<float>>(int64_t(model_.params().size()));
    adam_cfg_.lr = o.learning_rate;
    adam_cfg_.beta1 = cfg_.optimizer.adam_beta1;
    adam_cfg_.beta2 = cfg_.optimizer.adam_beta2;
    adam_cfg_.eps = cfg_.optimizer.adam_eps;
    for (int e = 0; e < E_; ++e) NewEpisode(e);
    per_obs_ = envs_[0].env->obs_floats_per_agent();
    // One collection: R steps of every row, laid out step-major as the model's batch.
    const auto n = static_cast<size_t>(n_);
    obs_.resize(n * per_obs_);
    mem_.resize(n * size_t(H_));
    hist_.resize(n * size_t(L_) * size_t(H_));
    first_.resize(n);
    group_.resize(n);
    action_.resize(n);
    reward_.resize(n);
    value_.resize(n);
    ret_.resize(n);
    ended_.resize(n);
    for (int64_t t = 0; t < R_; ++t) {
      for (int64_t r = 0; r < rows_; ++r) group_[size_t(t * rows_ + r)] = int32_t(t * E_ + r / A_);
    }
    logits_.resize(size_t(rows_) * size_t(mc_.num_actions));
    new_mem_.resize(size_t(rows_) * size_t(H_));
    enc_.resize(size_t(rows_) * size_t(H_));
    acts_.resize(size_t(A_));
  }

  BehaviourCloningResult Run() {
    auto last_progress = start_;
    while (result_.samples < o_.max_env_steps) {
      if (o_.max_seconds > 0 && Since(start_) >= o_.max_seconds) break;
      if (o_.stop && o_.stop->load()) break;
      for (int t = 0; t < R_; ++t) Step(t);
      ComputeReturns();
      TrainOnCollection();
      result_.samples += n_;
      result_.expert_throughput = finished_ > 0 ? throughput_sum_ / double(finished_) : 0.0;
      result_.policy_share = double(policy_steps_) / double(result_.samples);
      const auto now = Clock::now();
      if (o_.progress &&
          std::chrono::duration<double>(now - last_progress).count() >= o_.progress_every_s) {
        last_progress = now;
        const double s = Since(start_);
        fmt::print(*o_.progress,
                   "[bc {:6.0f}s] samples {:>10} | {:>6.0f} samples/s | cross-entropy {:.3f} | "
                   "expert actions matched {:.3f} | {} throughput {:.3f} ({} ep){}\n",
                   s, result_.samples, double(result_.samples) / s, result_.loss, result_.accuracy,
                   o_.dagger ? "collection" : "expert", result_.expert_throughput, finished_,
                   o_.dagger ? fmt::format(" | policy acted {:.3f}, beta {:.2f}",
                                           result_.policy_share, ExpertShare())
                             : "");
        o_.progress->flush();
      }
    }
    result_.seconds = Since(start_);
    if (!o_.out.empty()) {
      model::SaveCheckpoint(model_, o_.out,
                            {{"bc_expert", o_.expert},
                             {"bc_samples", std::to_string(result_.samples)},
                             {"bc_accuracy", fmt::format("{:.4f}", result_.accuracy)}});
    }
    return result_;
  }

 private:
  static double Since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  void NewEpisode(int e) {
    ExpertEnv& x = envs_[size_t(e)];
    const uint64_t episode_seed = util::DeriveSeed(seed_, uint64_t(e) << 32 | x.episodes++);
    env::Episode ep = source_->Make(episode_seed);
    ep.config.obs_radius = mc_.obs_size / 2;
    x.env = std::make_unique<env::Environment>(std::move(ep.grid), ep.config);
    if (x.env->num_agents() != A_) {
      throw std::invalid_argument(
          fmt::format("bc: episode has {} agents, env.num_agents is {}", x.env->num_agents(), A_));
    }
    x.buffers = std::make_unique<env::EnvBuffers>(A_, x.env->obs_radius());
    x.env->Reset(episode_seed, x.buffers->view());
    x.expert = env::MakePolicy(o_.expert, episode_seed);
    x.expert->Reset(episode_seed);
  }

  // Step t of the collection: the model's inputs and value kept, the expert's actions taken.
  void Step(int t) {
    // This step's rows of the collection are the model's inference batch as well.
    const size_t base = size_t(t) * size_t(rows_);
    float* step_obs = obs_.data() + base * per_obs_;
    for (int e = 0; e < E_; ++e) {
      const auto& src = envs_[size_t(e)].buffers->observations;
      std::copy(src.begin(), src.end(), step_obs + size_t(e) * A_ * per_obs_);
    }
    std::copy(memory_.memory().begin(), memory_.memory().end(), mem_.begin() + long(base * H_));
    std::copy(memory_.history().begin(), memory_.history().end(),
              hist_.begin() + long(base * L_ * H_));
    std::copy(memory_.first_step().begin(), memory_.first_step().end(),
              first_.begin() + long(base));
    model_.Infer(memory_.Batch(step_obs), {o_.dagger ? logits_.data() : nullptr,
                                           value_.data() + base, new_mem_.data(), enc_.data()});
    const double beta = ExpertShare();
    for (int e = 0; e < E_; ++e) {
      ExpertEnv& x = envs_[size_t(e)];
      x.expert->Act(x.view.Read(*x.env), acts_);
      for (int a = 0; a < A_; ++a) action_[base + size_t(e) * A_ + size_t(a)] = acts_[size_t(a)];
      if (beta < 1.0) MixInPolicy(e, beta);
      x.env->Step(acts_, x.buffers->view());
      for (int a = 0; a < A_; ++a) {
        const size_t k = base + size_t(e) * A_ + size_t(a);
        reward_[k] = x.buffers->rewards[size_t(a)];
        ended_[k] = x.env->done() ? 1 : 0;
      }
    }
    memory_.Update(new_mem_, enc_);
    for (int e = 0; e < E_; ++e) {
      if (!envs_[size_t(e)].env->done()) continue;
      throughput_sum_ += envs_[size_t(e)].env->metrics().avg_throughput;
      ++finished_;
      NewEpisode(e);
      memory_.StartEpisode(e);
    }
  }

  // DAgger's beta: the probability that an agent's step is the expert's (1 without DAgger).
  double ExpertShare() const {
    if (!o_.dagger) return 1.0;
    const double ramp = o_.dagger_ramp * double(o_.max_env_steps);
    return ramp > 0 ? std::max(0.0, 1.0 - double(result_.samples) / ramp) : 0.0;
  }

  // Environment e's actions (acts_, the expert's): each agent's replaced, with probability
  // 1 - beta, by one sampled from the policy's logits of this step.
  void MixInPolicy(int e, double beta) {
    const int K = mc_.num_actions;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    weights_.resize(size_t(K));
    for (int a = 0; a < A_; ++a) {
      if (u(act_rng_) < beta) continue;
      const float* l = logits_.data() + (size_t(e) * A_ + size_t(a)) * size_t(K);
      const float mx = *std::max_element(l, l + K);
      for (int k = 0; k < K; ++k) weights_[size_t(k)] = std::exp(double(l[k] - mx));
      std::discrete_distribution<int> pick(weights_.begin(), weights_.end());
      acts_[size_t(a)] = pick(act_rng_);
      ++policy_steps_;
    }
  }

  // n-step returns under the behaviour (the expert, or DAgger's mix), bootstrapped from the
  // model's value at the last step (and
  // at an episode's truncation).
  void ComputeReturns() {
    const float gamma = float(cfg_.ppo.gamma);
    for (int64_t r = 0; r < rows_; ++r) {
      float g = value_[size_t((R_ - 1) * rows_ + r)];
      for (int t = R_ - 1; t >= 0; --t) {
        const size_t k = size_t(t * rows_ + r);
        if (ended_[k]) g = value_[k];
        g = reward_[k] + gamma * g;
        ret_[k] = g;
      }
    }
  }

  // `epochs` Adam steps on the whole collection; the first one's loss and accuracy reported.
  void TrainOnCollection() {
    const model::StepBatch<float> batch{
        n_,          obs_.data(),      mem_.data(), hist_.data(), first_.data(),
        mem_.data(), int64_t(R_) * E_, A_,          group_.data()};
    const CloningLoss loss{action_.data(), ret_.data(), mc_.num_actions, 1.0f / float(n_),
                           float(o_.value_loss_coeff)};
    for (int epoch = 0; epoch < o_.epochs; ++epoch) {
      double ce_sum = 0.0;
      int64_t correct = 0;
      std::mutex stats_mu;
      model_.ZeroGrads();
      model_.TrainStep(
          batch,
          [&](int64_t row0, int64_t cnt, const float* lg, const float* val, float* dl, float* dv) {
            double ce = 0.0;
            int64_t ok = 0;
            loss(row0, cnt, lg, val, dl, dv, ce, ok);
            std::lock_guard lock(stats_mu);
            ce_sum += ce;
            correct += ok;
          },
          /*dropout=*/true, &dropout_rng_);
      if (epoch == 0) {
        result_.loss = ce_sum / double(n_);
        result_.accuracy = double(correct) / double(n_);
      }
      const int64_t active = model_.trainable_prefix();
      const double norm = o_.max_grad_norm > 0
                              ? nn::clip_grad_norm(model_.grads().data(), active, o_.max_grad_norm)
                              : 0.0;
      if (!std::isfinite(norm)) throw std::runtime_error("bc: gradient is not finite");
      adam_->Step(model_.params().data(), model_.grads().data(), active, adam_cfg_);
      ++result_.updates;
    }
  }

  const Clock::time_point start_ = Clock::now();
  const BehaviourCloningOptions& o_;
  const config::Config& cfg_;
  const model::ModelConfig mc_;
  model::SrmtModel<float> model_;
  const uint64_t seed_;
  std::unique_ptr<nn::Adam<float>> adam_;
  nn::AdamConfig adam_cfg_;
  std::mt19937_64 dropout_rng_;
  std::mt19937_64 act_rng_;  // DAgger: who acts, and the policy's sampled actions
  const std::unique_ptr<env::EpisodeSource> source_;
  const int E_, A_, H_, L_, R_;
  const int64_t rows_, n_;
  std::vector<ExpertEnv> envs_;
  model::AgentMemory memory_;
  size_t per_obs_ = 0;
  std::vector<float> obs_, mem_, hist_;
  std::vector<uint8_t> first_;
  std::vector<int32_t> group_, action_;
  std::vector<float> reward_, value_, ret_;
  std::vector<uint8_t> ended_;
  std::vector<float> logits_, new_mem_, enc_;
  std::vector<int32_t> acts_;
  BehaviourCloningResult result_;
  double throughput_sum_ = 0.0;
  int64_t finished_ = 0;
  int64_t policy_steps_ = 0;     // DAgger: agent-steps the policy acted
  std::vector<double> weights_;  // DAgger: one agent's action probabilities (unnormalised)
};

}  // namespace

BehaviourCloningResult RunBehaviourCloning(const BehaviourCloningOptions& o) {
  return BehaviourCloning(o).Run();
}

}  // namespace srmt::learner
