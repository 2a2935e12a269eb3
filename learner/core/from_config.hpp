// The learner core's settings taken from the experiment config (one place for the mapping).
#pragma once

#include "common/config/config.hpp"
#include "learner/core/gae.hpp"
#include "learner/core/lr_scheduler.hpp"
#include "learner/core/ppo_loss.hpp"

namespace srmt::learner {

PpoLossConfig PpoLossConfigFrom(const config::Config& config);
AdvantagesConfig AdvantagesConfigFrom(const config::Config& config);
LrSchedulerConfig LrSchedulerConfigFrom(const config::Config& config);

}  // namespace srmt::learner
