// Private to common/transport: plain messages <-> generated IDL samples (arrays moved, not
// copied) and the clock every sample's timestamp uses.
#pragma once

#include <cstdint>

#include "common/transport/messages.hpp"
#include "srmt_idl/metricsPubSubTypes.h"
#include "srmt_idl/statusPubSubTypes.h"
#include "srmt_idl/trajectoryPubSubTypes.h"

namespace srmt::transport {

// Nanoseconds of std::chrono::system_clock (comparable across processes of one host).
int64_t NowNs();

// Moves every array of `from` into `to` and copies the header; `from`'s header stays.
void MoveToIdl(TrajectoryMessage& from, msg::Trajectory& to);
TrajectoryMessage MoveFromIdl(msg::Trajectory& from);

msg::Metrics ToIdl(const MetricsMessage& from);
MetricsMessage FromIdl(const msg::Metrics& from);
msg::Status ToIdl(const StatusMessage& from);
StatusMessage FromIdl(const msg::Status& from);

}  // namespace srmt::transport
