// Field-by-field conversions between messages.hpp and the fastddsgen types.
#include "common/transport/idl_conversions.hpp"

#include <chrono>

namespace srmt::transport {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void MoveToIdl(TrajectoryMessage& from, msg::Trajectory& to) {
  to.type_version(from.type_version);
  to.experiment(from.experiment);
  to.worker_id(from.worker_id);
  to.env_id(from.env_id);
  to.sequence_number(from.sequence_number);
  to.weights_version(from.weights_version);
  to.publish_time_ns(from.publish_time_ns);
  to.rollout(from.rollout);
  to.num_agents(from.num_agents);
  to.obs_shape(from.obs_shape);
  to.hidden_size(from.hidden_size);
  to.history_len(from.history_len);
  to.shared_memory_size(from.shared_memory_size);
  to.num_actions(from.num_actions);
  to.observations(std::move(from.observations));
  to.history(std::move(from.history));
  to.shared_memory(std::move(from.shared_memory));
  to.first_step(std::move(from.first_step));
  to.actions(std::move(from.actions));
  to.log_probs(std::move(from.log_probs));
  to.logits(std::move(from.logits));
  to.values(std::move(from.values));
  to.rewards(std::move(from.rewards));
  to.dones(std::move(from.dones));
  to.time_outs(std::move(from.time_outs));
  to.valids(std::move(from.valids));
}

TrajectoryMessage MoveFromIdl(msg::Trajectory& from) {
  TrajectoryMessage to;
  to.type_version = from.type_version();
  to.experiment = std::move(from.experiment());
  to.worker_id = from.worker_id();
  to.env_id = from.env_id();
  to.sequence_number = from.sequence_number();
  to.weights_version = from.weights_version();
  to.publish_time_ns = from.publish_time_ns();
  to.rollout = from.rollout();
  to.num_agents = from.num_agents();
  to.obs_shape = std::move(from.obs_shape());
  to.hidden_size = from.hidden_size();
  to.history_len = from.history_len();
  to.shared_memory_size = from.shared_memory_size();
  to.num_actions = from.num_actions();
  to.observations = std::move(from.observations());
  to.history = std::move(from.history());
  to.shared_memory = std::move(from.shared_memory());
  to.first_step = std::move(from.first_step());
  to.actions = std::move(from.actions());
  to.log_probs = std::move(from.log_probs());
  to.logits = std::move(from.logits());
  to.values = std::move(from.values());
  to.rewards = std::move(from.rewards());
  to.dones = std::move(from.dones());
  to.time_outs = std::move(from.time_outs());
  to.valids = std::move(from.valids());
  return to;
}

msg::Metrics ToIdl(const MetricsMessage& from) {
  msg::Metrics to;
  to.type_version(from.type_version);
  to.experiment(from.from.experiment);
  to.role(from.from.role);
  to.host(from.from.host);
  to.pid(from.from.pid);
  to.step(from.step);
  to.wall_time_s(from.wall_time_s);
  for (const auto& [name, value] : from.values) {
    msg::MetricValue v;
    v.name(name);
    v.value(value);
    to.values().push_back(std::move(v));
  }
  return to;
}

MetricsMessage FromIdl(const msg::Metrics& from) {
  MetricsMessage to;
  to.type_version = from.type_version();
  to.from = {from.experiment(), from.role(), from.host(), from.pid()};
  to.step = from.step();
  to.wall_time_s = from.wall_time_s();
  for (const auto& v : from.values()) to.values.emplace_back(v.name(), v.value());
  return to;
}

msg::Status ToIdl(const StatusMessage& from) {
  msg::Status to;
  to.type_version(from.type_version);
  to.experiment(from.from.experiment);
  to.role(from.from.role);
  to.host(from.from.host);
  to.pid(from.from.pid);
  to.state(from.state);
  to.heartbeat(from.heartbeat);
  to.wall_time_s(from.wall_time_s);
  for (const auto& [name, value] : from.counters) {
    msg::Counter c;
    c.name(name);
    c.value(value);
    to.counters().push_back(std::move(c));
  }
  return to;
}

StatusMessage FromIdl(const msg::Status& from) {
  StatusMessage to;
  to.type_version = from.type_version();
  to.from = {from.experiment(), from.role(), from.host(), from.pid()};
  to.state = from.state();
  to.heartbeat = from.heartbeat();
  to.wall_time_s = from.wall_time_s();
  for (const auto& c : from.counters()) to.counters.emplace_back(c.name(), c.value());
  return to;
}

}  // namespace srmt::transport
