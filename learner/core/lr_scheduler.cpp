// Learning-rate schedules of Sample Factory: constant and adaptive-KL (per minibatch or per epoch).
#include "learner/core/lr_scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/util/check.hpp"
#include "common/util/enum_names.hpp"

namespace srmt::learner {

namespace {

// In LrSchedule order (Sample Factory's --lr_schedule choices).
constexpr const char* kLrScheduleNames[] = {"constant", "kl_adaptive_minibatch",
                                            "kl_adaptive_epoch"};

}  // namespace

LrSchedule ParseLrSchedule(std::string_view name) {
  if (const auto schedule = util::ValueIn<LrSchedule>(kLrScheduleNames, name)) return *schedule;
  throw std::invalid_argument("unknown lr_schedule '" + std::string(name) + "' (expected " +
                              util::NamesIn(kLrScheduleNames) + ")");
}

std::string_view LrScheduleName(LrSchedule schedule) {
  return util::NameIn(kLrScheduleNames, schedule);
}

LrScheduler::LrScheduler(const LrSchedulerConfig& config)
    : config_(config), lr_(config.learning_rate) {
  SRMT_CHECK_GT(config.learning_rate, 0.0);
  SRMT_CHECK_GT(config.lr_schedule_kl_threshold, 0.0);
  SRMT_CHECK_GT(config.lr_adaptive_min, 0.0);
  SRMT_CHECK_LE(config.lr_adaptive_min, config.lr_adaptive_max);
  SRMT_CHECK_GE(config.num_batches_per_epoch, int64_t(1));
}

void LrScheduler::BeginTrainingIteration() { recent_kls_.clear(); }

double LrScheduler::AfterMinibatch(double kl_divergence_mean) {
  recent_kls_.push_back(kl_divergence_mean);
  if (config_.lr_schedule == LrSchedule::kKlAdaptiveMinibatch) lr_ = Update(1);
  return lr_;
}

double LrScheduler::AfterEpoch() {
  if (config_.lr_schedule == LrSchedule::kKlAdaptiveEpoch) {
    lr_ = Update(static_cast<size_t>(config_.num_batches_per_epoch));
  }
  return lr_;
}

double LrScheduler::Update(size_t num_recent_kls) {
  // Python's recent_kls[-n:] takes all when fewer exist; np.mean([]) is NaN: no change.
  const size_t n = std::min(num_recent_kls, recent_kls_.size());
  if (n == 0) return lr_;
  double sum = 0.0;
  for (size_t i = recent_kls_.size() - n; i < recent_kls_.size(); ++i) sum += recent_kls_[i];
  const double mean_kl = sum / static_cast<double>(n);
  double lr = lr_;
  if (mean_kl > 2.0 * config_.lr_schedule_kl_threshold) {
    lr = std::max(lr_ / 1.5, config_.lr_adaptive_min);
  }
  if (mean_kl < 0.5 * config_.lr_schedule_kl_threshold) {
    lr = std::min(lr_ * 1.5, config_.lr_adaptive_max);
  }
  return lr;
}

nlohmann::json LrScheduler::ToJson() const {
  return {{"lr_schedule", std::string(LrScheduleName(config_.lr_schedule))},
          {"lr", lr_},
          {"recent_kls", recent_kls_}};
}

void LrScheduler::LoadJson(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("lr_schedule") || !j.at("lr_schedule").is_string() ||
      !j.contains("lr") || !j.at("lr").is_number() || !j.contains("recent_kls") ||
      !j.at("recent_kls").is_array()) {
    throw std::invalid_argument("lr scheduler state: expected lr_schedule, lr, recent_kls in " +
                                j.dump());
  }
  const LrSchedule schedule = ParseLrSchedule(j.at("lr_schedule").get<std::string>());
  if (schedule != config_.lr_schedule) {
    throw std::invalid_argument("lr scheduler state is for " + j.at("lr_schedule").dump() +
                                ", this scheduler is " +
                                std::string(LrScheduleName(config_.lr_schedule)));
  }
  const double lr = j.at("lr").get<double>();
  if (!(std::isfinite(lr) && lr > 0.0)) {
    throw std::invalid_argument("lr scheduler state: invalid lr " + j.at("lr").dump());
  }
  std::vector<double> kls;
  for (const auto& kl : j.at("recent_kls")) {
    if (!kl.is_number()) throw std::invalid_argument("lr scheduler state: non-numeric KL");
    kls.push_back(kl.get<double>());
  }
  lr_ = lr;
  recent_kls_ = std::move(kls);
}

double masked_learning_rate(double lr, int64_t experience_size, int64_t num_invalids) {
  SRMT_CHECK_GT(experience_size, int64_t(0));
  SRMT_CHECK(num_invalids >= 0 && num_invalids <= experience_size, "num_invalids {} of {}",
             num_invalids, experience_size);
  if (num_invalids == 0) return lr;
  return lr * static_cast<double>(experience_size - num_invalids) /
         static_cast<double>(experience_size);
}

}  // namespace srmt::learner
