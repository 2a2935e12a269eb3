// Plain C++ forms of every DDS topic's sample; the rest of the code sees only these.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace srmt::transport {

// One published parameter set (idl/weights.idl). The writer fills type_version, checksum and
// publish_time_ns; a reader hands out only samples whose checksum matched.
struct WeightsMessage {
  uint32_t type_version = 0;
  std::string experiment;
  int64_t version = 0;
  int64_t publish_time_ns = 0;  // system_clock of the writer at publish
  uint32_t checksum = 0;        // CRC-32C of the params' bytes
  std::string model_config;     // JSON of the model config the params belong to
  std::vector<float> params;    // flat, in the model's ParamLayout order
};

// One trajectory chunk (idl/trajectory.idl): `rollout` steps of every agent of one environment.
// Layouts (time-major, row-major; model inputs have T + 1 steps) are in docs/transport.md.
struct TrajectoryMessage {
  uint32_t type_version = 0;
  std::string experiment;
  int32_t worker_id = 0;
  int32_t env_id = 0;
  int64_t sequence_number = 0;  // per (worker, env), 0, 1, 2, ...
  int64_t weights_version = 0;
  int64_t publish_time_ns = 0;
  int32_t rollout = 0;             // T
  int32_t num_agents = 0;          // A
  std::vector<int32_t> obs_shape;  // per-agent observation shape, e.g. (C, m, m)
  int32_t hidden_size = 0;         // H
  int32_t history_len = 0;         // L
  int32_t shared_memory_size = 0;  // agents in the shared-memory snapshot
  int32_t num_actions = 0;         // N

  std::vector<float> observations;   // (T+1, A, obs_shape...)
  std::vector<float> history;        // (T+1, A, L, H)
  std::vector<float> shared_memory;  // (T+1, shared_memory_size, H): row a is agent a's memory
  std::vector<uint8_t> first_step;   // (T+1, A)
  std::vector<int32_t> actions;      // (T, A)
  std::vector<float> log_probs;      // (T, A)
  std::vector<float> logits;         // (T, A, N)
  std::vector<float> values;         // (T, A)
  std::vector<float> rewards;        // (T, A)
  std::vector<uint8_t> dones;        // (T, A)
  std::vector<uint8_t> time_outs;    // (T, A)
  std::vector<uint8_t> valids;       // (T, A)

  // Bytes of all arrays (what the transport moves, headers aside).
  int64_t payload_bytes() const;
};

// Who published a metrics or status sample.
struct ProcessIdentity {
  std::string experiment;
  std::string role;  // learner, actor, env_server, monitor
  std::string host;
  int32_t pid = 0;
};

// Name/value pairs from one process (idl/metrics.idl).
struct MetricsMessage {
  uint32_t type_version = 0;
  ProcessIdentity from;
  int64_t step = 0;
  double wall_time_s = 0.0;
  std::vector<std::pair<std::string, double>> values;
};

// Heartbeat of one process (idl/status.idl).
struct StatusMessage {
  uint32_t type_version = 0;
  ProcessIdentity from;
  std::string state;
  int64_t heartbeat = 0;
  double wall_time_s = 0.0;
  std::vector<std::pair<std::string, int64_t>> counters;
};

// This process's identity (host name and pid filled in).
ProcessIdentity ThisProcess(std::string experiment, std::string role);

// "host:pid": names one process across the fleet (the monitor's rows, the learner's peers, the
// writer named in zero-copy weights blocks, the learner an actor takes weights from).
std::string ProcessKey(const ProcessIdentity& from);

// The value of the counter `name` in a heartbeat, if it carries one.
std::optional<int64_t> Counter(const StatusMessage& status, std::string_view name);

}  // namespace srmt::transport
