// Sizes and identities of the plain topic messages.
#include "common/transport/messages.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <array>

namespace srmt::transport {

int64_t TrajectoryMessage::payload_bytes() const {
  auto bytes = [](const auto& v) { return static_cast<int64_t>(v.size() * sizeof(v[0])); };
  return bytes(obs_shape) + bytes(observations) + bytes(history) + bytes(shared_memory) +
         bytes(first_step) + bytes(actions) + bytes(log_probs) + bytes(logits) + bytes(values) +
         bytes(rewards) + bytes(dones) + bytes(time_outs) + bytes(valids);
}

std::optional<int64_t> Counter(const StatusMessage& status, std::string_view name) {
  for (const auto& [key, value] : status.counters) {
    if (key == name) return value;
  }
  return std::nullopt;
}

ProcessIdentity ThisProcess(std::string experiment, std::string role) {
  std::array<char, 256> host{};
  if (gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  return {std::move(experiment), std::move(role), host.data(), static_cast<int32_t>(getpid())};
}

std::string ProcessKey(const ProcessIdentity& from) {
  return fmt::format("{}:{}", from.host, from.pid);
}

}  // namespace srmt::transport
