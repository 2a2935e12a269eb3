// Test helper for the PyTorch reference: runs the learner core on a JSON case, writes JSON.
// Usage: learner_core_cmd ppo|gae IN.json OUT.json (double precision throughout).
#include <cstdint>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learner/core/gae.hpp"
#include "learner/core/ppo_loss.hpp"
#include "learner/core/running_mean_std.hpp"

namespace {

using nlohmann::json;
using srmt::learner::PpoLossConfig;

template <typename T>
std::vector<T> Get(const json& j, const char* key) {
  return j.at(key).get<std::vector<T>>();
}

json RunPpo(const json& in) {
  const int64_t N = in.at("N").get<int64_t>(), A = in.at("A").get<int64_t>();
  PpoLossConfig config;
  config.ppo_clip_ratio = in.at("ppo_clip_ratio").get<double>();
  config.ppo_clip_value = in.at("ppo_clip_value").get<double>();
  config.value_loss_coeff = in.at("value_loss_coeff").get<double>();
  config.exploration_loss_coeff = in.at("exploration_loss_coeff").get<double>();
  const auto logits = Get<double>(in, "logits"), values = Get<double>(in, "values"),
             old_log_probs = Get<double>(in, "old_log_probs"),
             old_logits = Get<double>(in, "old_logits"), old_values = Get<double>(in, "old_values"),
             advantages = Get<double>(in, "advantages"), returns = Get<double>(in, "returns");
  const auto actions = Get<int32_t>(in, "actions");
  const auto valids = Get<uint8_t>(in, "valids");
  std::vector<double> d_logits(N * A, 0.0), d_values(N, 0.0);
  const auto s = srmt::learner::ppo_loss_forward_backward<double>(
      d_logits.data(), d_values.data(), logits.data(), values.data(), actions.data(),
      old_log_probs.data(), old_logits.data(), old_values.data(), advantages.data(), returns.data(),
      valids.data(), config, N, A);
  return {{"loss", s.loss},
          {"policy_loss", s.policy_loss},
          {"value_loss", s.value_loss},
          {"exploration_loss", s.exploration_loss},
          {"entropy", s.entropy},
          {"kl_divergence", s.kl_divergence},
          {"kl_divergence_max", s.kl_divergence_max},
          {"fraction_clipped", s.fraction_clipped},
          {"ratio_mean", s.ratio_mean},
          {"adv_mean", s.adv_mean},
          {"adv_std", s.adv_std},
          {"d_logits", d_logits},
          {"d_values", d_values}};
}

json RunGae(const json& in) {
  const int64_t K = in.at("K").get<int64_t>(), T = in.at("T").get<int64_t>();
  const auto rewards = Get<float>(in, "rewards"), values = Get<float>(in, "values");
  const auto dones = Get<uint8_t>(in, "dones"), time_outs = Get<uint8_t>(in, "time_outs"),
             valids = Get<uint8_t>(in, "valids");
  srmt::learner::AdvantagesConfig config;
  config.gamma = in.at("gamma").get<double>();
  config.gae_lambda = in.at("gae_lambda").get<double>();
  config.value_bootstrap = in.at("value_bootstrap").get<bool>();
  const bool normalize = in.at("normalize_returns").get<bool>();
  srmt::learner::RunningMeanStd norm;
  if (normalize) norm.LoadJson(in.at("normalizer"));
  std::vector<float> adv(K * T), ret(K * T);
  srmt::learner::compute_advantages_returns(adv.data(), ret.data(), rewards.data(), dones.data(),
                                            time_outs.data(), values.data(), valids.data(), config,
                                            normalize ? &norm : nullptr, K, T);
  json out = {{"advantages", adv}, {"returns", ret}};
  if (normalize) out["normalizer"] = norm.ToJson();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: learner_core_cmd ppo|gae IN.json OUT.json\n";
    return 2;
  }
  try {
    std::ifstream in_file(argv[2]);
    if (!in_file) throw std::runtime_error(std::string("cannot open ") + argv[2]);
    const json in = json::parse(in_file);
    const std::string what = argv[1];
    json out;
    if (what == "ppo") {
      out = RunPpo(in);
    } else if (what == "gae") {
      out = RunGae(in);
    } else {
      throw std::runtime_error("unknown command " + what);
    }
    std::ofstream(argv[3]) << out.dump();
  } catch (const std::exception& e) {
    std::cerr << "learner_core_cmd: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
