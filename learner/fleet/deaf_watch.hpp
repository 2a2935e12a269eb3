// When a learner is deaf to its actors: live actors say they keep working (their heartbeats'
// agent_steps or chunks_dropped grow) while DDS delivers it no chunk. Plain logic, no DDS: the
// learner process feeds it heartbeats and the reader's delivery count and heals when it says.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>

namespace srmt::learner {

class DeafWatch {
 public:
  using Clock = std::chrono::steady_clock;
  // `after`: how long without a delivery, while actors work, counts as deaf; also the least
  // time between two heals.
  DeafWatch(std::chrono::duration<double> after, Clock::time_point start)
      : after_(after), delivered_at_(start), healed_at_(start) {}

  // An actor's heartbeat: `work` is its agent_steps + chunks_dropped.
  void Heard(const std::string& actor, int64_t work, Clock::time_point at) {
    auto [it, fresh] = work_.try_emplace(actor, work);
    if (!fresh && work > it->second) worked_at_ = at;
    it->second = work;
  }

  // The reader's delivery count now; true when it is time to heal (then the watch restarts:
  // the new reader gets a full period).
  bool DueToHeal(int64_t deliveries, Clock::time_point now) {
    if (deliveries != deliveries_) {
      deliveries_ = deliveries;
      delivered_at_ = now;
    }
    const bool actors_work = now - worked_at_ < std::chrono::seconds(3);
    if (!actors_work || now - delivered_at_ <= after_ || now - healed_at_ <= after_) return false;
    deaf_for_ = now - delivered_at_;
    healed_at_ = delivered_at_ = now;
    return true;
  }
  // How long it had been deaf when DueToHeal last said so.
  std::chrono::duration<double> deaf_for() const { return deaf_for_; }

 private:
  std::chrono::duration<double> after_;
  std::map<std::string, int64_t> work_;  // by actor (host:pid)
  Clock::time_point worked_at_{};        // when any actor's work last grew
  int64_t deliveries_ = -1;
  Clock::time_point delivered_at_, healed_at_;
  std::chrono::duration<double> deaf_for_{0.0};
};

}  // namespace srmt::learner
